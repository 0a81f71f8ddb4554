// Everything the design library offers, for the language binding: spaces, designs and their
// algebra, orthogonal and covering arrays, samples, PICT models, diagnosis and output, the
// coverage model with its predictions and recommendations, and Gao et al.'s strategies.
#pragma once

#include "tess/design/basic.hpp"
#include "tess/design/coverage_model.hpp"
#include "tess/design/covering.hpp"
#include "tess/design/design.hpp"
#include "tess/design/diagnosis.hpp"
#include "tess/design/orthogonal.hpp"
#include "tess/design/output.hpp"
#include "tess/design/pict.hpp"
#include "tess/design/recommend.hpp"
#include "tess/design/sample.hpp"
#include "tess/design/space.hpp"
#include "tess/design/strategies.hpp"
