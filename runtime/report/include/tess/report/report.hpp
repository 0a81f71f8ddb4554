// The whole plotting and page library in one include.
#pragma once
#include "tess/report/bar_plot.hpp"
#include "tess/report/csv.hpp"
#include "tess/report/flow_plot.hpp"
#include "tess/report/grid_plot.hpp"
#include "tess/report/line_plot.hpp"
#include "tess/report/page.hpp"
#include "tess/report/scatter_plot.hpp"
