#include "config_yaml.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <cstddef>
#include <map>
#include <sstream>
#include <string_view>
#include <utility>
#include <vector>

#include "config_reader.hpp"
#include "teleop/daemon/config/config_loader.hpp"

namespace teleop::daemon::detail {
namespace {

const std::string kDepthMessage = "nesting deeper than " + std::to_string(kMaxYamlDepth) +
                                  " levels of maps and lists; allowed: at most " +
                                  std::to_string(kMaxYamlDepth) +
                                  " (a teleopd file needs 5): close the brackets or flatten it";

/// Adds an issue at a 0-based line and column.
void issue_at(ConfigContext& ctx, std::size_t line, std::size_t column, const std::string& msg) {
  YAML::Mark mark;
  mark.line = static_cast<int>(line);
  mark.column = static_cast<int>(column);
  ctx.error_at(mark, "", msg);
}

bool is_blank(char c) {
  return c == ' ' || c == '\t';
}

/// True when `c` at `i` is followed by a blank or the end of the line (YAML indicators `: `, `- `).
bool indicator_at(std::string_view line, std::size_t i) {
  return i + 1 >= line.size() || is_blank(line[i + 1]);
}

/// Line-by-line checks that yaml-cpp reports vaguely or not at all: tabs in the indentation,
/// quoted strings left open at the end of their line, flow brackets nested too deep.
class PreScan {
 public:
  explicit PreScan(ConfigContext& ctx) : ctx_(ctx) {}

  void line(std::string_view text, std::size_t line_no) {
    std::size_t indent = 0;
    while (indent < text.size() && is_blank(text[indent])) {
      if (text[indent] == '\t') {
        issue_at(ctx_, line_no, indent,
                 "a tab in the indentation; YAML indents with spaces only: replace the tab with "
                 "spaces");
        return;
      }
      ++indent;
    }
    bool value_start = true;  // a quote or a bracket here opens a quoted scalar / a collection
    char quote = 0;
    std::size_t quote_column = 0;
    for (std::size_t i = indent; i < text.size(); ++i) {
      const char c = text[i];
      if (quote == '"') {
        if (c == '\\') {
          ++i;
        } else if (c == '"') {
          quote = 0;
        }
        continue;
      }
      if (quote == '\'') {
        if (c == '\'' && i + 1 < text.size() && text[i + 1] == '\'') {
          ++i;
        } else if (c == '\'') {
          quote = 0;
        }
        continue;
      }
      if (c == '#' && (i == 0 || is_blank(text[i - 1]))) {
        break;  // comment
      }
      if (is_blank(c)) {
        continue;
      }
      if ((c == '"' || c == '\'') && value_start) {
        quote = c;
        quote_column = i;
        value_start = false;
        continue;
      }
      if ((c == '[' || c == '{') && value_start) {
        ++flow_depth_;
        if (flow_depth_ > kMaxYamlDepth && !depth_reported_) {
          depth_reported_ = true;
          issue_at(ctx_, line_no, i, kDepthMessage);
        }
        continue;  // still at a value start
      }
      if ((c == ']' || c == '}') && flow_depth_ > 0) {
        --flow_depth_;
        value_start = false;
        continue;
      }
      if (c == ',' && flow_depth_ > 0) {
        value_start = true;
      } else if ((c == ':' || c == '-' || c == '?') && indicator_at(text, i)) {
        value_start = c == ':' || value_start;
      } else {
        value_start = false;
      }
    }
    if (quote != 0) {
      const std::string q(1, quote);
      issue_at(ctx_, line_no, quote_column,
               "unclosed quote: the string opened here with " + q +
                   " does not end on this line; add the closing " + q +
                   " (a quoted string must end on the line it starts)");
    }
  }

 private:
  ConfigContext& ctx_;
  int flow_depth_{0};
  bool depth_reported_{false};
};

void prescan(const std::string& text, ConfigContext& ctx) {
  PreScan scan(ctx);
  std::size_t pos = 0;
  std::size_t line_no = 0;
  const std::string_view all(text);
  while (pos < all.size()) {
    std::size_t eol = all.find('\n', pos);
    if (eol == std::string_view::npos) {
      eol = all.size();
    }
    std::string_view line = all.substr(pos, eol - pos);
    if (!line.empty() && line.back() == '\r') {
      line.remove_suffix(1);
    }
    scan.line(line, line_no);
    pos = eol + 1;
    ++line_no;
  }
}

/// 0-based line of the `---` that starts the second document, or -1 when there is none.
int second_document_line(const std::string& text) {
  bool content = false;  // a line of the first document seen
  int line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) {
      eol = text.size();
    }
    const std::string_view line = std::string_view(text).substr(pos, eol - pos);
    const bool marker =
        line.substr(0, 3) == "---" && (line.size() == 3 || is_blank(line[3]) || line[3] == '\r');
    if (marker && content) {
      return line_no;
    }
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (marker || (first != std::string_view::npos && line[first] != '#' && line[0] != '%')) {
      content = true;
    }
    pos = eol + 1;
    ++line_no;
  }
  return -1;
}

/// Walks the tree: duplicate keys, depth and the total number of values (aliases included).
class TreeCheck {
 public:
  explicit TreeCheck(ConfigContext& ctx) : ctx_(ctx) {}

  void walk(const YAML::Node& node, const std::string& path, int depth) {
    if (stopped_) {
      return;
    }
    if (++nodes_ > kMaxYamlNodes) {
      stopped_ = true;
      ctx_.error(node, path,
                 "more than " + std::to_string(kMaxYamlNodes) +
                     " values (an alias '*' counts its whole anchor each time); allowed: at most " +
                     std::to_string(kMaxYamlNodes));
      return;
    }
    if ((node.IsMap() || node.IsSequence()) && depth >= kMaxYamlDepth) {
      stopped_ = true;
      ctx_.error(node, path, kDepthMessage);
      return;
    }
    if (node.IsMap()) {
      std::map<std::string, YAML::Mark> seen;
      for (const auto& kv : node) {
        const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string();
        std::string child = path;
        if (!child.empty()) {
          child += '.';
        }
        child += key;
        if (kv.first.IsScalar()) {
          const auto [it, fresh] = seen.emplace(key, kv.first.Mark());
          if (!fresh) {
            ctx_.error(kv.first, child,
                       "duplicate key '" + key + "': first at line " +
                           std::to_string(it->second.line + 1) + " column " +
                           std::to_string(it->second.column + 1) +
                           "; a key may appear only once in a map: merge the two or delete one");
          }
        }
        walk(kv.second, child, depth + 1);
      }
    } else if (node.IsSequence()) {
      std::size_t i = 0;
      for (const auto& e : node) {
        walk(e, path + "[" + std::to_string(i++) + "]", depth + 1);
      }
    }
  }

 private:
  ConfigContext& ctx_;
  std::size_t nodes_{0};
  bool stopped_{false};
};

/// Records where each document starts; builds no nodes.
class DocumentStarts : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { start_ = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& /*mark*/, YAML::anchor_t /*anchor*/) override {}
  void OnAlias(const YAML::Mark& /*mark*/, YAML::anchor_t /*anchor*/) override {}
  void OnScalar(const YAML::Mark& /*mark*/, const std::string& /*tag*/, YAML::anchor_t /*anchor*/,
                const std::string& /*value*/) override {}
  void OnSequenceStart(const YAML::Mark& /*mark*/, const std::string& /*tag*/,
                       YAML::anchor_t /*anchor*/, YAML::EmitterStyle::value /*style*/) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& /*mark*/, const std::string& /*tag*/, YAML::anchor_t /*anchor*/,
                  YAML::EmitterStyle::value /*style*/) override {}
  void OnMapEnd() override {}

  [[nodiscard]] const YAML::Mark& start() const { return start_; }

 private:
  YAML::Mark start_;
};

/// Where the documents of `text` start, at most three, found with yaml-cpp's event parser.
/// yaml-cpp 0.7's parser does not consume a ',' outside a flow collection: it reports an empty
/// document at the same place on every call, so YAML::LoadAll never returns and grows memory (found
/// by fuzzing with the 4-byte file ",,$"). A document that starts where the previous one started is
/// that case, reported as a syntax error. Throws YAML::Exception on other syntax errors.
void check_documents(const std::string& text, ConfigContext& ctx) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  std::vector<YAML::Mark> starts;
  DocumentStarts handler;
  while (starts.size() < 3 && parser.HandleNextDocument(handler)) {
    const YAML::Mark& mark = handler.start();
    if (!starts.empty() && mark.pos == starts.back().pos) {
      const auto at = static_cast<std::size_t>(mark.pos);
      const char c = at < text.size() ? text[at] : ' ';
      const std::string shown = c == ',' ? std::string("','") : "'" + std::string(1, c) + "'";
      ctx.error_at(mark, "",
                   "YAML syntax error: unexpected " + shown +
                       " (a ',' separates items only inside [ ] or { }): delete it or quote the "
                       "value");
      return;
    }
    starts.push_back(mark);
  }
  if (starts.size() > 1) {
    const int line = second_document_line(text);
    YAML::Mark mark = starts[1];
    if (line >= 0) {
      mark.line = line;
      mark.column = 0;
    }
    ctx.error_at(mark, "",
                 "a second YAML document starts here; a teleopd file holds one document: delete "
                 "this '---' and what follows, or merge it into the first");
  }
}

}  // namespace

YAML::Node load_yaml_document(const std::string& text, const std::string& name) {
  ConfigContext ctx(name);
  prescan(text, ctx);
  if (!ctx.issues().empty()) {
    throw ConfigError(ctx.take_issues());
  }
  YAML::Node root;
  try {
    check_documents(text, ctx);
    if (!ctx.issues().empty()) {
      throw ConfigError(ctx.take_issues());
    }
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    ctx.error_at(e.mark, "", kDepthMessage);
    throw ConfigError(ctx.take_issues());
  } catch (const YAML::Exception& e) {
    ctx.error_at(e.mark, "", "YAML syntax error: " + e.msg);
    throw ConfigError(ctx.take_issues());
  }
  if (!root.IsDefined()) {
    return YAML::Node(YAML::NodeType::Null);
  }
  TreeCheck check(ctx);
  check.walk(root, "", 0);
  if (!ctx.issues().empty()) {
    throw ConfigError(ctx.take_issues());
  }
  return root;
}

}  // namespace teleop::daemon::detail
