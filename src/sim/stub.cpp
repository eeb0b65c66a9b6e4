#include "flyloc/sim/scenario.hpp"
