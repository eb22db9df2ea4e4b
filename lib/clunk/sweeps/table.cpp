// Sweep tables: CSV and JSON lines text, reading them back, merging shards, the resume journal.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "clunk/errors.hpp"
#include "clunk/scene/parameters.hpp"
#include "clunk/scene/scene_writer.hpp"
#include "clunk/sweeps/hdf5_table.hpp"
#include "clunk/sweeps/sweep.hpp"
#include "clunk/util/number_text.hpp"
#include "clunk/util/json_text.hpp"
#include "clunk/util/sha256.hpp"
#include "clunk/version.hpp"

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

constexpr std::string_view kBom = "\xEF\xBB\xBF";  // a UTF-8 byte order mark
constexpr std::string_view kIdentityLine = "# sweep: ";

std::string shard_text(const Shard& s) { return std::to_string(s.index) + "/" + std::to_string(s.count); }

bool has_identity(const SweepTable& t) { return !t.identity.design_sha256.empty(); }

// The leading '#' lines of a CSV table split into the provenance lines and the identity's JSON (each line
// with its '\n' and without a '\r' before it).
struct CommentHead {
  std::string provenance_lines, identity;
};
CommentHead split_comment_head(std::string_view head) {
  CommentHead h;
  for (std::size_t at = 0; at < head.size();) {
    const std::size_t end = std::min(head.find('\n', at), head.size());
    std::string_view l = head.substr(at, end - at);
    at = end + 1;
    if (l.ends_with('\r')) l.remove_suffix(1);
    if (l.starts_with(kIdentityLine)) h.identity = std::string(l.substr(kIdentityLine.size()));
    else h.provenance_lines.append(l).append("\n");
  }
  return h;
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

// A provenance read from a table must write back as the same lines (CSV comments are split on '\n' and lose a
// trailing '\r'): the plain keys are strings free of control characters, scene_toml a string free of them but
// for '\n' and '\t'. InputError naming `source` and the key.
void check_provenance_text(const std::string& provenance, const std::string& source) {
  if (provenance.empty()) return;
  const ojson p = provenance_object(provenance);
  const auto control_in = [](const std::string& s, std::string_view allowed) {
    return std::any_of(s.begin(), s.end(), [&](char c) {
      const auto b = static_cast<unsigned char>(c);
      return (b < 0x20 || b == 0x7F) && allowed.find(c) == std::string_view::npos;
    });
  };
  const auto check = [&](const char* key, std::string_view allowed) {
    if (!p.contains(key)) return;
    if (!p.at(key).is_string()) throw InputError(source, std::string("provenance ") + key, "is not a string");
    if (control_in(p.at(key).get<std::string>(), allowed))
      throw InputError(source, std::string("provenance ") + key, "holds a control character");
  };
  for (const ProvenanceKey& k : kProvenanceKeys)
    if (!k.json) check(k.name, "");
  check("scene_toml", "\n\t");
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
    if (has_identity(t)) sink(std::string(kIdentityLine) + identity_json(t) + "\n");
    sink(table_csv_header(t.columns));
    for (const Row& r : t.rows) sink(table_csv_row(t.columns, r));
  } else if (format == "jsonl") {
    ojson p = provenance_object(t.provenance);
    if (has_identity(t)) p["sweep"] = ojson::parse(identity_json(t));
    if (!p.empty()) sink(json_text(ojson{{"provenance", p}}) + "\n");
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

std::size_t invalid_utf8_at(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t n = 0;  // continuation bytes
    unsigned lo = 0x80, hi = 0xBF;  // the range of the first continuation byte
    if (c >= 0xC2 && c <= 0xDF) n = 1;
    else if (c >= 0xE0 && c <= 0xEF) n = 2, lo = c == 0xE0 ? 0xA0 : 0x80, hi = c == 0xED ? 0x9F : 0xBF;
    else if (c >= 0xF0 && c <= 0xF4) n = 3, lo = c == 0xF0 ? 0x90 : 0x80, hi = c == 0xF4 ? 0x8F : 0xBF;
    else return i;
    for (std::size_t k = 1; k <= n; ++k) {
      if (i + k >= s.size()) return i;
      const auto b = static_cast<unsigned char>(s[i + k]);
      if (b < (k == 1 ? lo : 0x80) || b > (k == 1 ? hi : 0xBF)) return i;
    }
    i += n + 1;
  }
  return std::string_view::npos;
}

SweepTable parse_table(std::string_view bytes, const std::string& format, const std::string& source) {
  SweepTable t;
  if (format == "hdf5") {
    t = hdf5_table_read(bytes, source);
    check_provenance_text(t.provenance, source);
    return t;
  }
  if (bytes.starts_with(kBom)) bytes.remove_prefix(kBom.size());
  if (const std::size_t bad = invalid_utf8_at(bytes); bad != std::string_view::npos)
    throw InputError(source, "line " + std::to_string(1 + std::count(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(bad), '\n')),
                     "is not valid UTF-8");
  std::string identity;
  if (format == "csv") {
    std::size_t skipped = 0;
    const std::string_view head = comment_head(bytes, &skipped);
    CommentHead h = split_comment_head(head);
    t.provenance = provenance_from_comment_text(h.provenance_lines, source);
    identity = std::move(h.identity);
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
        ojson p = j["provenance"];
        if (!p.is_object()) throw InputError(source, where, "provenance is not an object");
        if (p.contains("sweep")) identity = p["sweep"].dump(), p.erase("sweep");
        if (!p.empty()) t.provenance = p.dump();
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
  check_provenance_text(t.provenance, source);
  if (!identity.empty()) check_identity_json(identity, &t, source);
  return t;
}

std::string rows_sha256(const SweepTable& t) {
  Sha256 h;
  h.update(table_csv_header(t.columns));
  for (const Row& r : t.rows) h.update(table_csv_row(t.columns, r));
  return h.hex();
}

std::string identity_json(const SweepTable& t) {
  const SweepIdentity& id = t.identity;
  return ojson{{"design_sha256", id.design_sha256}, {"cases", id.design_cases}, {"shard", shard_text(id.shard)},
               {"rows_sha256", rows_sha256(t)}}
      .dump();
}

void check_identity_json(std::string_view json, SweepTable* t, const std::string& source) {
  const auto j = nlohmann::json::parse(json, nullptr, false);
  const auto hex64 = [&](const char* key) {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_string() || it->get<std::string>().size() != 64 ||
        it->get<std::string>().find_first_not_of("0123456789abcdef") != std::string::npos)
      throw InputError(source, std::string("sweep: ") + key, "is not a SHA-256 (64 lowercase hexadecimal digits)");
    return it->get<std::string>();
  };
  if (j.is_discarded() || !j.is_object()) throw InputError(source, "sweep", "the table's identity is not a JSON object");
  SweepIdentity id;
  id.design_sha256 = hex64("design_sha256");
  const std::string rows = hex64("rows_sha256");
  if (!j.contains("cases") || !j["cases"].is_number_unsigned())
    throw InputError(source, "sweep: cases", "is not a whole number");
  id.design_cases = j["cases"].get<std::size_t>();
  if (!j.contains("shard") || !j["shard"].is_string()) throw InputError(source, "sweep: shard", "is not a text i/N");
  id.shard = parse_shard(j["shard"].get<std::string>(), source + ": sweep: shard");
  t->identity = id;
  if (rows_sha256(*t) != rows)
    throw InputError(source, "rows_sha256", "the rows differ from those written (the table was edited or damaged)");
}

namespace {

// Every table has its identity, all of one design cut into the same shards, each shard once and holding
// exactly its cases (i, i + N, ... below the design's size), and no shard missing.
void check_shard_identities(const std::vector<SweepTable>& shards, const std::vector<std::string>& sources) {
  const SweepIdentity& first = shards[0].identity;
  std::map<std::size_t, std::size_t> by_index;  // shard index -> table
  for (std::size_t s = 0; s < shards.size(); ++s) {
    const SweepIdentity& id = shards[s].identity;
    if (!has_identity(shards[s]))
      throw InputError(sources[s], "sweep", "the table records no sweep identity (design fingerprint, shard, case range): "
                                            "it cannot be checked (run its shard again with this clunk)");
    if (id.design_sha256 != first.design_sha256)
      throw InputError(sources[s], "design_sha256", "is a shard of another sweep than " + sources[0] +
                                                        " (another scene, design or clunk build)");
    if (id.shard.count != first.shard.count || id.design_cases != first.design_cases)
      throw InputError(sources[s], "shard", shard_text(id.shard) + " of " + std::to_string(id.design_cases) + " cases, but " +
                                                sources[0] + " is " + shard_text(first.shard) + " of " +
                                                std::to_string(first.design_cases));
    const auto [at, fresh] = by_index.emplace(id.shard.index, s);
    if (!fresh) throw InputError(sources[s], "shard " + shard_text(id.shard), "is also in " + sources[at->second]);
    const std::size_t want = shard_size(id.design_cases, id.shard);
    if (shards[s].rows.size() != want)
      throw InputError(sources[s], "cases", std::to_string(shards[s].rows.size()) + " rows for the " + std::to_string(want) +
                                                " cases of shard " + shard_text(id.shard) + ": a case range is missing");
    for (std::size_t r = 0; r < want; ++r) {
      const auto c = static_cast<std::size_t>(std::get<std::int64_t>(shards[s].rows[r][0]));
      if (c != id.shard.index + r * id.shard.count)
        throw InputError(sources[s], "case " + std::to_string(c), "is not case " + std::to_string(r) + " of shard " +
                                                                     shard_text(id.shard) + " (an edited or foreign row)");
    }
  }
  for (std::size_t i = 0; i < first.shard.count && i <= shards.size(); ++i)
    if (!by_index.count(i))
      throw InputError("merge", "shard " + shard_text({i, first.shard.count}), "is missing (every shard of the design is needed)");
}

}  // namespace

SweepTable merge_tables(const std::vector<SweepTable>& shards, const std::vector<std::string>& sources) {
  if (shards.empty()) throw InputError("merge", "shards", "needs at least one table");
  check_shard_identities(shards, sources);
  SweepTable out;
  out.columns = shards[0].columns;
  // Compared as unordered objects: each format reads its keys back in its own order.
  const auto without_command_line = [](const std::string& text) {
    nlohmann::json p = nlohmann::json::parse(provenance_object(text).dump());
    p.erase("command_line");
    return p;
  };
  const nlohmann::json prov = without_command_line(shards[0].provenance);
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
  out.identity = {shards[0].identity.design_sha256, Shard{}, shards[0].identity.design_cases};
  return out;
}

std::string design_fingerprint(const Scene& scene, const Design& design) {
  Sha256 h;
  h.update("clunk sweep design 2\nbuild ");
  h.update(version());
  h.update(" ");
  h.update(git_commit());
  h.update("\nscene\n");
  h.update(scene_to_toml(scene));
  h.update("design " + nlohmann::json(design.paths).dump() + " " + std::to_string(design.size()) + "\n");
  std::string line;
  for (const auto& c : design.cases) {
    line.clear();
    for (double v : c) line.append(shortest_number_text(v)).append(",");
    h.update(line.append("\n"));
  }
  return h.hex();
}

std::string sweep_fingerprint(const Scene& scene, const Design& design, const Shard& shard) {
  return sha256_hex("clunk sweep journal 2\n" + design_fingerprint(scene, design) + "\nshard " + shard_text(shard) + "\n");
}

std::string journal_header(const std::string& fingerprint) {
  return nlohmann::json{{"clunk_sweep_journal", 2}, {"fingerprint", fingerprint}}.dump() + "\n";
}

namespace {

constexpr std::string_view kLineCheck = ",\"sha256\":\"";

std::string line_checksum(const std::string& fingerprint, std::string_view body) {
  Sha256 h;
  h.update(fingerprint);
  h.update("\n");
  h.update(body);
  return h.hex();
}

}  // namespace

std::string journal_line(const std::string& fingerprint, std::size_t index, const Row& row) {
  ojson cells = ojson::array();
  for (const Cell& c : row) cells.push_back(json_cell(c));
  std::string body = json_text(ojson{{"case", index}, {"row", cells}});
  body.pop_back();  // the closing '}': the checksum is the last member
  const std::string check = line_checksum(fingerprint, body);
  return body.append(kLineCheck).append(check).append("\"}\n");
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
                         "the journal belongs to another sweep (the scene, a setting, the design, the shard or the clunk "
                         "build changed); remove it or use --force");
    } else {
      const std::string_view text_line = text.substr(at, end - at);
      const std::size_t check_at = text_line.rfind(kLineCheck);
      if (check_at == std::string_view::npos || text_line.size() != check_at + kLineCheck.size() + 64 + 2 ||
          !text_line.ends_with("\"}") ||
          line_checksum(fingerprint, text_line.substr(0, check_at)) != text_line.substr(check_at + kLineCheck.size(), 64))
        throw InputError(source, where, "its checksum does not match (the journal was edited or damaged); remove it or use --force");
      if (j.is_discarded() || !j.is_object() || !j.contains("case") || !j["case"].is_number_unsigned() ||
          !j.contains("row") || !j["row"].is_array() || j["row"].size() != columns.size())
        throw InputError(source, where, "is not a journal row of this sweep");
      Row r;
      for (std::size_t c = 0; c < columns.size(); ++c)
        r.push_back(cell_from_json(j["row"][c], columns[c].type, source, where + ", " + columns[c].name));
      const auto index = j["case"].get<std::size_t>();
      if (!std::holds_alternative<std::int64_t>(r[0]) || static_cast<std::size_t>(std::get<std::int64_t>(r[0])) != index)
        throw InputError(source, where, "its case differs from its row's");
      if (!rows.emplace(index, std::move(r)).second)
        throw InputError(source, where, "case " + std::to_string(index) + " is in the journal twice (two runs wrote to it?); remove it or use --force");
    }
    at = end + 1;
  }
  if (line == 0 && !text.empty()) throw InputError(source, "line 1", "is not a clunk sweep journal");
  if (valid_bytes) *valid_bytes = at;
  return rows;
}

}  // namespace clunk
