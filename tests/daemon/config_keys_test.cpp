// The key table (teleop/daemon/config/config_keys.hpp) against docs/configuration.md and the loader:
// the docs list exactly the table's keys with the same default, allowed values and meaning; each
// range the loader checks is the one the docs write; the docs give each key the table's type (by
// its allowed and default texts) and unit (in [...] in its meaning); and the loader reads exactly
// the table's keys (found from its unknown-key errors, which list every key read in a map).
#include "teleop/daemon/config/config_keys.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "teleop/daemon/config/config_error.hpp"
#include "teleop/daemon/config/config_loader.hpp"
#include "teleop/daemon/services/control_protocol.hpp"

namespace {

using teleop::daemon::config_keys;
using teleop::daemon::ConfigKey;

struct DocRow {
  std::string default_text;
  std::string allowed;
  std::string meaning;
};

std::string trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(' ');
  const std::size_t b = s.find_last_not_of(' ');
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

/// Cells of a markdown table row, split at '|' not escaped as "\|".
std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  for (std::size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '|' && line[i - 1] != '\\') {
      cells.push_back(trim(cur));
      cur.clear();
    } else {
      cur += line[i];
    }
  }
  return cells;
}

/// Rows of the key tables of docs/configuration.md, by path in the form of ConfigKey::path.
std::map<std::string, DocRow> doc_rows() {
  std::ifstream in(std::string(TELEOP_SOURCE_DIR) + "/docs/configuration.md");
  EXPECT_TRUE(in.good());
  std::map<std::string, DocRow> rows;
  std::string section;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) {
      const std::size_t a = line.find('`');
      const std::size_t b = line.find(":`");
      section = (a == 3 && b != std::string::npos) ? line.substr(4, b - 4) : "";
      continue;
    }
    if (section.empty() || line.rfind("| `", 0) != 0) {
      continue;
    }
    const std::vector<std::string> c = cells_of(line);
    if (c.size() != 4) {
      ADD_FAILURE() << "docs row without 4 cells: " << line;
      continue;
    }
    std::string key = c[0].substr(1, c[0].size() - 2);
    if (section == "filters") {
      key = "filters.*." + key;
    } else if (section != "logging") {  // the logging/recording/control_socket table: full paths
      key = section + "." + key;
    }
    EXPECT_TRUE(rows.emplace(key, DocRow{c[1], c[2], c[3]}).second) << "twice in docs: " << key;
  }
  return rows;
}

TEST(ConfigKeys, DocsListExactlyTheTableKeysWithTheirDefaultsAllowedValuesAndMeanings) {
  const std::map<std::string, DocRow> rows = doc_rows();
  ASSERT_GT(rows.size(), 100U);
  std::set<std::string> in_table;
  for (const ConfigKey& key : config_keys()) {
    const std::string path(key.path);
    EXPECT_TRUE(in_table.insert(path).second) << "twice in the table: " << path;
    const auto it = rows.find(path);
    if (it == rows.end()) {
      ADD_FAILURE() << path << " is in the key table but not in docs/configuration.md";
      continue;
    }
    EXPECT_EQ(it->second.default_text, key.default_text) << path << ": default";
    EXPECT_EQ(it->second.allowed, key.allowed) << path << ": allowed";
    EXPECT_EQ(it->second.meaning, key.meaning) << path << ": meaning";
  }
  for (const auto& [path, row] : rows) {
    EXPECT_TRUE(in_table.count(path) == 1) << path << " is in docs but not in the key table";
  }
}

/// The unit the docs give a key: the first "[...]" of its meaning, up to a ", " ("[m, slave
/// space]" is in m); empty when the meaning has none.
std::string unit_in(const std::string& meaning) {
  const std::size_t a = meaning.find('[');
  const std::size_t b = meaning.find(']', a);
  if (a == std::string::npos || b == std::string::npos) {
    return {};
  }
  const std::string inside = meaning.substr(a + 1, b - a - 1);
  return inside.substr(0, inside.find(", "));
}

bool is_integral(double v) {
  return !std::isfinite(v) || v == std::floor(v);
}

/// Whether the docs' allowed/default texts are of the kind `type` says (bool, list, enum, ...).
std::string type_problem(const ConfigKey& key, const DocRow& row) {
  using teleop::daemon::KeyType;
  const bool bool_text = row.allowed == "bool";
  if ((key.type == KeyType::kBool) != bool_text) {
    return "allowed 'bool' if and only if the key is a bool";
  }
  if ((key.type == KeyType::kList) != (row.allowed.rfind("list of ", 0) == 0)) {
    return "allowed 'list of ...' if and only if the key is a list";
  }
  if ((key.type == KeyType::kMap) != (row.allowed.rfind("inline map", 0) == 0)) {
    return "allowed 'inline map ...' if and only if the key is a map";
  }
  const bool numeric = key.type == KeyType::kNumber || key.type == KeyType::kInteger;
  if (numeric && !key.range) {
    return "a number without a range";
  }
  if (!numeric && key.type != KeyType::kVector && key.range) {
    return "a range on a key that holds no number";
  }
  if (key.type == KeyType::kInteger &&
      (!is_integral(key.range->min) || !is_integral(key.range->max))) {
    return "an integer with a fractional bound";
  }
  if (key.type == KeyType::kVector && row.default_text.rfind('[', 0) != 0 &&
      row.allowed.find('[') == std::string::npos) {
    return "a vector whose default and allowed texts show no [...]";
  }
  if (key.type == KeyType::kEnum && row.allowed.rfind("as ", 0) != 0) {
    // "a, b, c": the spellings, lower case.
    std::stringstream list(row.allowed);
    std::string word;
    while (std::getline(list, word, ',')) {
      word = trim(word);
      if (word.empty() ||
          word.find_first_not_of("abcdefghijklmnopqrstuvwxyz_") != std::string::npos) {
        return "an enum whose allowed text is not a list of spellings";
      }
    }
  }
  return {};
}

TEST(ConfigKeys, DocsGiveEachKeyTheTypeAndUnitOfTheTable) {
  const std::map<std::string, DocRow> rows = doc_rows();
  int with_unit = 0;
  for (const ConfigKey& key : config_keys()) {
    const auto it = rows.find(std::string(key.path));
    if (it == rows.end()) {
      continue;  // reported by DocsListExactlyTheTableKeys...
    }
    EXPECT_EQ(unit_in(it->second.meaning), key.unit)
        << key.path << ": the docs' meaning gives the unit in [...]: '" << it->second.meaning
        << "'";
    with_unit += key.unit.empty() ? 0 : 1;
    EXPECT_EQ(type_problem(key, it->second), "") << key.path;
  }
  EXPECT_GT(with_unit, 50);
}

TEST(ConfigKeys, EachRangeTheLoaderChecksOpensTheAllowedTextOfTheDocs) {
  int ranges = 0;
  for (const ConfigKey& key : config_keys()) {
    if (!key.range) {
      continue;
    }
    ++ranges;
    const std::string r = teleop::daemon::describe_for_docs(*key.range);
    const std::string allowed(key.allowed);
    EXPECT_TRUE(allowed.rfind(r, 0) == 0 || allowed.rfind("each " + r, 0) == 0)
        << key.path << ": the loader checks " << r << ", the docs say '" << allowed << "'";
  }
  EXPECT_GT(ranges, 70);
  // mapping.k and the control socket's set-scale: one range.
  const ConfigKey* k = teleop::daemon::find_config_key("mapping.k");
  ASSERT_NE(k, nullptr);
  EXPECT_EQ(k->range->min, teleop::daemon::kMinScale);
  EXPECT_EQ(k->range->max, teleop::daemon::kMaxScale);
  EXPECT_EQ(teleop::daemon::describe_for_docs(*k->range), "0.01..100");
}

TEST(ConfigKeys, PatternsNameListEntriesAndBothFilters) {
  EXPECT_EQ(teleop::daemon::config_key_pattern("can.drives[12].bus"), "can.drives[i].bus");
  EXPECT_EQ(teleop::daemon::config_key_pattern("filters.slave.beta"), "filters.*.beta");
  EXPECT_EQ(teleop::daemon::config_key_pattern("filters.masterx"), "filters.masterx");
  ASSERT_NE(teleop::daemon::find_config_key("master.mock.faults[3].kind"), nullptr);
  EXPECT_EQ(teleop::daemon::find_config_key("loop.rate_hz")->unit, "Hz");
  EXPECT_EQ(teleop::daemon::find_config_key("loop.rate_hz")->range->max, 4000.0);
  EXPECT_EQ(teleop::daemon::find_config_key("loop.rate"), nullptr);
}

/// A file with every section, list entry and sub-map, each holding the key `zz_probe`.
std::string probe_config() {
  return R"(zz_probe: 1
loop: {zz_probe: 1}
master:
  zz_probe: 1
  backend: replay
  mock:
    zz_probe: 1
    tremor:
      zz_probe: 1
      components: [{zz_probe: 1}]
    buttons: [{zz_probe: 1}]
    faults: [{zz_probe: 1}]
  replay: {zz_probe: 1}
  openhaptics: {zz_probe: 1}
filters:
  zz_probe: 1
  master: {zz_probe: 1}
  slave: {zz_probe: 1}
mapping:
  zz_probe: 1
  clutch: {zz_probe: 1}
  latency_compensation: {zz_probe: 1}
slave:
  zz_probe: 1
  robot_file: robots/puma560.yaml
  workspace: {zz_probe: 1}
  ik: {zz_probe: 1}
can:
  zz_probe: 1
  buses: [{zz_probe: 1}]
  drives: [{zz_probe: 1}]
  emulation: {zz_probe: 1}
safety: {zz_probe: 1}
fixtures:
  zz_probe: 1
  axis: {zz_probe: 1}
  regions: [{zz_probe: 1}]
haptics: {zz_probe: 1}
logging: {zz_probe: 1}
recording: {zz_probe: 1}
control_socket: {zz_probe: 1}
)";
}

/// Every key path the loader read (in ConfigKey::path form), from the unknown-key errors.
std::set<std::string> keys_the_loader_reads(int& probes) {
  std::set<std::string> out;
  probes = 0;
  try {
    (void)teleop::daemon::parse_config(probe_config(), "probe.yaml",
                                       std::string(TELEOP_SOURCE_DIR) + "/config");
    ADD_FAILURE() << "the probe file was accepted";
  } catch (const teleop::daemon::ConfigError& e) {
    for (const teleop::daemon::ConfigIssue& issue : e.issues()) {
      const std::string marker = "allowed here: ";
      const std::size_t at = issue.message.find(marker);
      if (issue.message.find("unknown key 'zz_probe'") == std::string::npos ||
          at == std::string::npos) {
        continue;
      }
      ++probes;
      const std::string map =
          issue.path.substr(0, issue.path.size() - std::string("zz_probe").size());
      std::stringstream list(issue.message.substr(at + marker.size()));
      std::string key;
      while (std::getline(list, key, ',')) {
        out.insert(teleop::daemon::config_key_pattern(map + trim(key)));
      }
    }
  }
  return out;
}

TEST(ConfigKeys, TheLoaderReadsExactlyTheTableKeys) {
  int probes = 0;
  const std::set<std::string> read = keys_the_loader_reads(probes);
  EXPECT_EQ(probes, 31);  // every map of probe_config()
  std::set<std::string> in_table;
  for (const ConfigKey& key : config_keys()) {
    in_table.emplace(key.path);
  }
  for (const std::string& path : read) {
    // A map the loader descends into (a section, `master.mock`, `filters.*`) is not a key.
    bool container = path.find('.') == std::string::npos || path == "filters.*";
    for (const std::string& k : in_table) {
      container = container || k.rfind(path + ".", 0) == 0 || k.rfind(path + "[i].", 0) == 0;
    }
    EXPECT_TRUE(in_table.count(path) == 1 || container)
        << path << " is read by the loader but not in the key table";
  }
  for (const std::string& path : in_table) {
    EXPECT_TRUE(read.count(path) == 1)
        << path << " is in the key table but the loader never reads it";
  }
}

}  // namespace
