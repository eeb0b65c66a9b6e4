#include "flyloc/core/error.hpp"

namespace flyloc {
namespace {
std::string compose(const std::string& source, int line, const std::string& field,
                    const std::string& message) {
  std::string s = source;
  if (line > 0) s.append(":").append(std::to_string(line));
  if (!s.empty()) s.append(": ");
  if (!field.empty()) s.append("'").append(field).append("': ");
  s.append(message);
  return s;
}
}  // namespace

InputError::InputError(std::string source, int line, std::string field, const std::string& message)
    : std::runtime_error(compose(source, line, field, message)),
      source_(std::move(source)),
      line_(line),
      field_(std::move(field)) {}

}  // namespace flyloc
