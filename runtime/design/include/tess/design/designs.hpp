// Everything the design library offers, for the language binding: spaces, designs and their
// algebra, orthogonal and covering arrays, samples, PICT models, diagnosis and output.
#pragma once

#include "tess/design/basic.hpp"
#include "tess/design/covering.hpp"
#include "tess/design/design.hpp"
#include "tess/design/diagnosis.hpp"
#include "tess/design/orthogonal.hpp"
#include "tess/design/output.hpp"
#include "tess/design/pict.hpp"
#include "tess/design/sample.hpp"
#include "tess/design/space.hpp"
