// Temporary: replaced by the real estimators.
#include "flyloc/estimation/estimators.hpp"
namespace flyloc {
Estimate estimate(Method, std::span<const Observation>, const EstimateOptions&) { return {}; }
}  // namespace flyloc
