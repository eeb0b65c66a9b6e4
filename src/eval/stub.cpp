#include "flyloc/core/records.hpp"
