#include "flyloc/core/estimate.hpp"

namespace flyloc {

std::string_view to_string(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kUnobservable: return "unobservable";
    case Status::kInsufficient: return "insufficient";
    case Status::kFailed: return "failed";
  }
  return "failed";
}

}  // namespace flyloc
