// Checks a DemoRecord before it is written: sizes agree with its steps, numbers are finite,
// actions lie in [-1, 1], dones are 0 or 1.
#pragma once
#include "hdf5_util.hpp"
#include "layout.hpp"

namespace tess::data {

// Returns the demo's trailing dimensions; `w.key` is the demo's group ("data/demo_3").
Dims check_demo(const DemoRecord& demo, const Where& w);

}  // namespace tess::data
