#pragma once
// The Estimate record lives in core (io and report read it without the solvers).
#include "flyloc/core/estimate.hpp"
