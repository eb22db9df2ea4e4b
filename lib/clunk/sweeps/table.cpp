// Sweep tables: CSV and JSON lines text, reading them back, merging shards, the resume journal.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "clunk/errors.hpp"
#include "clunk/scene/parameters.hpp"
#include "clunk/sweeps/hdf5_table.hpp"
#include "clunk/sweeps/sweep.hpp"
#include "clunk/util/number_text.hpp"
#include "clunk/util/json_text.hpp"

namespace clunk {
namespace {

using ojson = nlohmann::ordered_json;

bool missing(const Cell& c) {
  if (std::holds_alternative<std::monostate>(c)) return true;
  if (const double* d = std::get_if<double>(&c)) return !std::isfinite(*d);
  return false;
}

std::string csv_cell(const Cell& c) {
  if (missing(c)) return {};
  if (const auto* i = std::get_if<std::int64_t>(&c)) return std::to_string(*i);
  if (const auto* d = std::get_if<double>(&c)) return shortest_number_text(*d);
  const std::string& s = std::get<std::string>(c);
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) {
    if (ch == '"') q += '"';
    q += ch;
  }
  return q + "\"";
}

ojson json_cell(const Cell& c) {
  if (missing(c)) return nullptr;
  if (const auto* i = std::get_if<std::int64_t>(&c)) return *i;
  if (const auto* d = std::get_if<double>(&c)) return *d;
  return std::get<std::string>(c);
}

Cell cell_from_text(const std::string& text, ColumnType type, const std::string& source, const std::string& field) {
  if (text.empty()) return std::monostate{};
  if (type == ColumnType::text) return text;
  double v = 0.0;
  std::string why;
  if (!parse_number_text(text, v, why)) throw InputError(source, field, "'" + text + "' " + why);
  if (type == ColumnType::real) return v;
  if (v != std::floor(v) || std::abs(v) > 9.0e15) throw InputError(source, field, "'" + text + "' is not a whole number");
  return static_cast<std::int64_t>(v);
}

Cell cell_from_json(const nlohmann::json& j, ColumnType type, const std::string& source, const std::string& field) {
  if (j.is_null()) return std::monostate{};
  if (type == ColumnType::text && j.is_string()) return j.get<std::string>();
  if (type == ColumnType::integer && j.is_number_integer()) return j.get<std::int64_t>();
  if (type == ColumnType::real && j.is_number()) return j.get<double>();
  throw InputError(source, field, "has a value of the wrong type");
}

// RFC 4180 records; line numbers of the record starts in *lines.
std::vector<std::vector<std::string>> csv_records(std::string_view t, const std::string& source, std::vector<std::size_t>* lines) {
  std::vector<std::vector<std::string>> out;
  std::size_t i = 0, line = 1;
  while (i < t.size()) {
    std::vector<std::string> rec;
    lines->push_back(line);
    while (true) {
      std::string cell;
      if (i < t.size() && t[i] == '"') {
        ++i;
        while (true) {
          if (i >= t.size()) throw InputError(source, "line " + std::to_string(lines->back()), "unterminated quoted field");
          if (t[i] == '"') {
            if (i + 1 < t.size() && t[i + 1] == '"') cell += '"', i += 2;
            else { ++i; break; }
          } else {
            if (t[i] == '\n') ++line;
            cell += t[i++];
          }
        }
      } else {
        while (i < t.size() && t[i] != ',' && t[i] != '\n' && t[i] != '\r') cell += t[i++];
      }
      rec.push_back(std::move(cell));
      if (i < t.size() && t[i] == ',') { ++i; continue; }
      if (i < t.size() && t[i] == '\r') ++i;
      if (i < t.size() && t[i] == '\n') ++i, ++line;
      break;
    }
    out.push_back(std::move(rec));
  }
  return out;
}

std::uint64_t fnv1a(std::string_view s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

// The keys of the provenance's comment lines and HDF5 attributes, in order; `json`: written as JSON text.
struct ProvenanceKey {
  const char* name;
  bool json;
};
constexpr ProvenanceKey kProvenanceKeys[] = {{"clunk_version", false}, {"git_commit", false}, {"command_line", true},
                                             {"scene_source", true},   {"scene_sha256", false}, {"solver", true}};

ojson provenance_object(const std::string& text) {
  if (text.empty()) return ojson::object();
  ojson p = ojson::parse(text, nullptr, false);
  if (p.is_discarded() || !p.is_object()) throw InputError("provenance", "text", "is not a JSON object");
  return p;
}

// The leading '#' lines of a text table (each with its '\n') and the count of them.
std::string_view comment_head(std::string_view t, std::size_t* lines) {
  std::size_t at = 0;
  *lines = 0;
  while (at < t.size() && t[at] == '#') {
    const std::size_t end = t.find('\n', at);
    at = end == std::string_view::npos ? t.size() : end + 1;
    ++*lines;
  }
  return t.substr(0, at);
}

}  // namespace

std::string provenance_comment_text(const std::string& provenance) {
  if (provenance.empty()) return {};
  const ojson p = provenance_object(provenance);
  std::string s;
  for (const ProvenanceKey& k : kProvenanceKeys) {
    if (!p.contains(k.name)) continue;
    const ojson& v = p.at(k.name);
    s.append("# ").append(k.name).append(": ").append(k.json || !v.is_string() ? v.dump() : v.get<std::string>()).append("\n");
  }
  if (p.contains("scene_toml")) {
    const std::string toml = p.at("scene_toml").get<std::string>();
    for (std::size_t at = 0; at < toml.size();) {
      const std::size_t end = std::min(toml.find('\n', at), toml.size());
      s.append("# scene_toml| ").append(toml, at, end - at).append("\n");
      at = end + 1;
    }
  }
  return s;
}

std::string provenance_from_comment_text(std::string_view lines, const std::string& source) {
  if (lines.empty()) return {};
  ojson p = ojson::object();
  std::string toml;
  bool has_toml = false;
  std::size_t line = 0;
  for (std::size_t at = 0; at < lines.size();) {
    const std::size_t end = std::min(lines.find('\n', at), lines.size());
    const std::string_view l = lines.substr(at, end - at);
    at = end + 1;
    ++line;
    const std::string where = "line " + std::to_string(line);
    if (l.starts_with("# scene_toml| ")) {
      toml.append(l.substr(14)).append("\n");
      has_toml = true;
      continue;
    }
    bool known = false;
    for (const ProvenanceKey& k : kProvenanceKeys) {
      const std::string head = std::string("# ") + k.name + ": ";
      if (!l.starts_with(head)) continue;
      const std::string_view v = l.substr(head.size());
      if (k.json) {
        p[k.name] = ojson::parse(v, nullptr, false);
        if (p[k.name].is_discarded()) throw InputError(source, where, std::string(k.name) + " is not JSON");
      } else {
        p[k.name] = std::string(v);
      }
      known = true;
    }
    if (!known) throw InputError(source, where, "is not a provenance line ('# key: value' or '# scene_toml| ...')");
  }
  if (has_toml) p["scene_toml"] = toml;
  return p.dump();
}

std::vector<std::pair<std::string, std::string>> provenance_attribute_pairs(const std::string& provenance) {
  std::vector<std::pair<std::string, std::string>> a;
  const ojson p = provenance_object(provenance);
  for (const auto& [k, v] : p.items()) a.emplace_back(k, v.is_string() ? v.get<std::string>() : v.dump());
  return a;
}

std::string table_csv_header(const std::vector<Column>& columns) {
  std::string s;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) s += ',';
    s += csv_cell(Cell{columns[i].name});
  }
  return s + "\n";
}

std::string table_csv_row(const std::vector<Column>& columns, const Row& row) {
  std::string s;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) s += ',';
    s += csv_cell(row[i]);
  }
  return s + "\n";
}

std::string table_jsonl_row(const std::vector<Column>& columns, const Row& row) {
  ojson j = ojson::object();
  for (std::size_t i = 0; i < columns.size(); ++i) j[columns[i].name] = json_cell(row[i]);
  return json_text(j) + "\n";
}

std::string format_from_extension(const std::string& path) {
  const auto ends = [&](const std::string& e) { return path.size() > e.size() && path.compare(path.size() - e.size(), e.size(), e) == 0; };
  if (ends(".csv")) return "csv";
  if (ends(".jsonl") || ends(".ndjson")) return "jsonl";
  if (ends(".h5") || ends(".hdf5")) return "hdf5";
  return "";
}

bool have_hdf5() { return hdf5_available(); }

void stream_table(const SweepTable& t, const std::string& format, const std::function<void(std::string_view)>& sink) {
  if (format == "csv") {
    sink(provenance_comment_text(t.provenance));
    sink(table_csv_header(t.columns));
    for (const Row& r : t.rows) sink(table_csv_row(t.columns, r));
  } else if (format == "jsonl") {
    if (!t.provenance.empty()) sink(json_text(ojson{{"provenance", provenance_object(t.provenance)}}) + "\n");
    for (const Row& r : t.rows) sink(table_jsonl_row(t.columns, r));
  } else if (format == "hdf5") {
    sink(hdf5_table_image(t));
  } else {
    throw InputError("format", format, "unknown (csv, jsonl or hdf5)");
  }
}

std::string format_table(const SweepTable& t, const std::string& format) {
  std::string s;
  stream_table(t, format, [&](std::string_view piece) { s.append(piece); });
  return s;
}

SweepTable parse_table(std::string_view bytes, const std::string& format, const std::string& source) {
  SweepTable t;
  if (format == "hdf5") return hdf5_table_read(bytes, source);
  if (format == "csv") {
    std::size_t skipped = 0;
    const std::string_view head = comment_head(bytes, &skipped);
    t.provenance = provenance_from_comment_text(head, source);
    std::vector<std::size_t> lines;
    auto recs = csv_records(bytes.substr(head.size()), source, &lines);
    for (std::size_t& l : lines) l += skipped;
    if (recs.empty()) throw InputError(source, "header", "the file is empty");
    for (const std::string& n : recs[0]) t.columns.push_back({n, column_type(n)});
    for (std::size_t r = 1; r < recs.size(); ++r) {
      const std::string where = "line " + std::to_string(lines[r]);
      if (recs[r].size() != t.columns.size())
        throw InputError(source, where, std::to_string(recs[r].size()) + " fields for " + std::to_string(t.columns.size()) + " columns");
      Row row;
      for (std::size_t c = 0; c < t.columns.size(); ++c)
        row.push_back(cell_from_text(recs[r][c], t.columns[c].type, source, where + ", " + t.columns[c].name));
      t.rows.push_back(std::move(row));
    }
  } else if (format == "jsonl") {
    std::size_t at = 0, line = 0;
    while (at < bytes.size()) {
      auto end = bytes.find('\n', at);
      if (end == std::string_view::npos) end = bytes.size();
      const std::string_view text = bytes.substr(at, end - at);
      at = end + 1;
      ++line;
      const std::string where = "line " + std::to_string(line);
      const auto j = nlohmann::ordered_json::parse(text, nullptr, false);
      if (j.is_discarded() || !j.is_object()) throw InputError(source, where, "is not a JSON object");
      if (line == 1 && j.size() == 1 && j.contains("provenance")) {
        if (!j["provenance"].is_object()) throw InputError(source, where, "provenance is not an object");
        t.provenance = j["provenance"].dump();
        continue;
      }
      if (t.columns.empty())
        for (const auto& [k, v] : j.items()) t.columns.push_back({k, column_type(k)});
      if (j.size() != t.columns.size()) throw InputError(source, where, "has different keys from the first row");
      Row row;
      std::size_t c = 0;
      for (const auto& [k, v] : j.items()) {
        if (k != t.columns[c].name) throw InputError(source, where, "has different keys from the first row");
        row.push_back(cell_from_json(v, t.columns[c].type, source, where + ", " + k));
        ++c;
      }
      t.rows.push_back(std::move(row));
    }
    if (t.columns.empty()) throw InputError(source, "rows", "the file is empty");
  } else {
    throw InputError(source, "format", "unknown '" + format + "' (csv, jsonl or hdf5)");
  }
  if (t.columns.empty() || t.columns[0].name != "case" || t.columns[0].type != ColumnType::integer)
    throw InputError(source, "case", "the first column must be 'case': not a clunk sweep table");
  for (const Row& r : t.rows)
    if (!std::holds_alternative<std::int64_t>(r[0]) || std::get<std::int64_t>(r[0]) < 0)
      throw InputError(source, "case", "every row needs a case index >= 0");
  return t;
}

SweepTable merge_tables(const std::vector<SweepTable>& shards, const std::vector<std::string>& sources) {
  if (shards.empty()) throw InputError("merge", "shards", "needs at least one table");
  SweepTable out;
  out.columns = shards[0].columns;
  const auto without_command_line = [](const std::string& text) {
    ojson p = provenance_object(text);
    p.erase("command_line");
    return p;
  };
  const ojson prov = without_command_line(shards[0].provenance);
  for (std::size_t s = 1; s < shards.size(); ++s)
    if (without_command_line(shards[s].provenance) != prov)
      throw InputError(sources[s], "provenance", "differs from that of " + sources[0] +
                                                     " (another scene, solver settings or clunk build; only the command line may differ)");
  if (!prov.empty()) out.provenance = prov.dump();
  std::vector<std::pair<std::int64_t, std::pair<std::size_t, std::size_t>>> order;  // case, (shard, row)
  for (std::size_t s = 0; s < shards.size(); ++s) {
    if (shards[s].columns.size() != out.columns.size() ||
        !std::equal(out.columns.begin(), out.columns.end(), shards[s].columns.begin(),
                    [](const Column& a, const Column& b) { return a.name == b.name; }))
      throw InputError(sources[s], "columns", "differ from those of " + sources[0]);
    for (std::size_t r = 0; r < shards[s].rows.size(); ++r)
      order.push_back({std::get<std::int64_t>(shards[s].rows[r][0]), {s, r}});
  }
  std::sort(order.begin(), order.end());
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto [c, at] = order[k];
    if (k > 0 && order[k - 1].first == c)
      throw InputError(sources[at.first], "case " + std::to_string(c), "is also in " + sources[order[k - 1].second.first]);
    if (c != static_cast<std::int64_t>(k))
      throw InputError("merge", "case " + std::to_string(k), "is in no shard (a shard is missing or incomplete)");
    out.rows.push_back(shards[at.first].rows[at.second]);
  }
  return out;
}

std::string sweep_fingerprint(const Scene& scene, const Design& design, const Shard& shard) {
  std::string s = "clunk sweep 1\n";
  for (const std::string& p : parameter_paths(scene)) s += p + "=" + number_text(get_parameter(scene, p)) + "\n";
  s += "design";
  for (const std::string& p : design.paths) s += " " + p;
  s += "\n";
  for (const auto& c : design.cases) {
    for (double v : c) s += number_text(v) + ",";
    s += "\n";
  }
  s += "shard " + std::to_string(shard.index) + "/" + std::to_string(shard.count) + "\n";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a(s)));
  return std::string(buf) + "-" + std::to_string(design.size());
}

std::string journal_header(const std::string& fingerprint) {
  return nlohmann::json{{"clunk_sweep_journal", 1}, {"fingerprint", fingerprint}}.dump() + "\n";
}

std::string journal_line(std::size_t index, const Row& row) {
  ojson cells = ojson::array();
  for (const Cell& c : row) cells.push_back(json_cell(c));
  return json_text(ojson{{"case", index}, {"row", cells}}) + "\n";
}

std::map<std::size_t, Row> parse_journal(std::string_view text, const std::vector<Column>& columns,
                                         const std::string& fingerprint, const std::string& source,
                                         std::size_t* valid_bytes) {
  std::map<std::size_t, Row> rows;
  std::size_t at = 0, line = 0;
  while (true) {
    const auto end = text.find('\n', at);
    if (end == std::string_view::npos) break;  // a torn last line (or none): ignored
    const auto j = nlohmann::json::parse(text.substr(at, end - at), nullptr, false);
    ++line;
    const std::string where = "line " + std::to_string(line);
    if (line == 1) {
      if (j.is_discarded() || !j.is_object() || !j.contains("fingerprint") || !j.contains("clunk_sweep_journal"))
        throw InputError(source, where, "is not a clunk sweep journal");
      if (j["fingerprint"] != fingerprint)
        throw InputError(source, "fingerprint",
                         "the journal belongs to a different sweep (scene, design or shard changed); remove it or use --force");
    } else {
      if (j.is_discarded() || !j.is_object() || !j.contains("case") || !j["case"].is_number_unsigned() ||
          !j.contains("row") || !j["row"].is_array() || j["row"].size() != columns.size())
        throw InputError(source, where, "is not a journal row of this sweep");
      Row r;
      for (std::size_t c = 0; c < columns.size(); ++c)
        r.push_back(cell_from_json(j["row"][c], columns[c].type, source, where + ", " + columns[c].name));
      rows[j["case"].get<std::size_t>()] = std::move(r);
    }
    at = end + 1;
  }
  if (line == 0 && !text.empty()) throw InputError(source, "line 1", "is not a clunk sweep journal");
  if (valid_bytes) *valid_bytes = at;
  return rows;
}

}  // namespace clunk
