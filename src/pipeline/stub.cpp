// Temporary: replaced by the real pipeline.
#include "flyloc/pipeline/localize.hpp"
namespace flyloc {
LocalizeResult localize(const LocalizeInput&, const LocalizeOptions&) { return {}; }
}  // namespace flyloc
