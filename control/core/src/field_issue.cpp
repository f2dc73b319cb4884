#include "teleop/core/field_issue.hpp"

#include <sstream>

namespace teleop {

std::string describe(const std::vector<FieldIssue>& issues) {
  std::string out;
  for (const FieldIssue& i : issues) {
    out += out.empty() ? "" : "; ";
    out += i.field.empty() ? i.message : i.field + ": " + i.message;
  }
  return out;
}

void append_prefixed(std::vector<FieldIssue>& out, const std::string& prefix,
                     const std::vector<FieldIssue>& issues) {
  for (const FieldIssue& i : issues) {
    out.push_back(FieldIssue{prefix + i.field, i.message});
  }
}

}  // namespace teleop
