#include "core/file_format.hpp"

#include <cctype>
#include <map>

#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/provenance.hpp"

namespace dspbench::file_format {

namespace {
const std::map<std::string, int>& kinds() {
  static const std::map<std::string, int> k = {{"cell", 1},     {"filter_log", 1}, {"results", 1}, {"artefact", 1},
                                               {"table", 1},    {"report", 1},     {"dataset", 1},    {"curve", 1},
                                               {"filter_diagnosis", 1}, {"experiment", 1}};
  return k;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

struct Style {
  std::string open, close;
};
Style style_for(const std::string& path) {
  if (ends_with(path, ".tex")) return {"% ", ""};
  if (ends_with(path, ".html") || ends_with(path, ".htm") || ends_with(path, ".md")) return {"<!-- ", " -->"};
  return {"# ", ""};
}

const char* const kOpeners[] = {"# dspbench ", "% dspbench ", "<!-- dspbench "};

std::string known_kinds() {
  std::string out;
  for (const auto& [k, v] : kinds()) out += (out.empty() ? "" : ", ") + k;
  return out;
}

// Parses the first line; throws naming `path` when it is not a well-formed header.
Header parse_header(const std::string& text, const std::string& path) {
  const size_t eol = text.find('\n');
  DSP_DEMAND(eol != std::string::npos,
             "'" << path << "' is truncated: its dspbench header line has no end (the file is " << text.size()
                 << " bytes)");
  std::string line = text.substr(0, eol);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  std::string rest;
  for (const char* opener : kOpeners) {
    const std::string o = opener;
    if (line.compare(0, o.size(), o) == 0) {
      rest = line.substr(o.size());
      break;
    }
  }
  if (ends_with(rest, " -->")) rest.resize(rest.size() - 4);
  // rest = "<kind> v<N> fnv1a64=<16 hex>"
  const size_t s1 = rest.find(' ');
  const size_t s2 = s1 == std::string::npos ? std::string::npos : rest.find(' ', s1 + 1);
  DSP_DEMAND(s2 != std::string::npos, "'" << path << "': malformed dspbench header line '" << line << "'");
  Header h;
  h.kind = rest.substr(0, s1);
  const std::string version = rest.substr(s1 + 1, s2 - s1 - 1);
  const std::string digest = rest.substr(s2 + 1);
  DSP_DEMAND(version.size() >= 2 && version.size() <= 6 && version[0] == 'v' &&
                 version.find_first_not_of("0123456789", 1) == std::string::npos,
             "'" << path << "': malformed format version '" << version << "' in its header line");
  h.version = std::stoi(version.substr(1));
  const std::string prefix = "fnv1a64=";
  DSP_DEMAND(digest.size() == prefix.size() + 16 && digest.compare(0, prefix.size(), prefix) == 0 &&
                 digest.find_first_not_of("0123456789abcdef", prefix.size()) == std::string::npos,
             "'" << path << "': malformed checksum '" << digest << "' in its header line");
  h.digest = digest.substr(prefix.size());
  h.body_offset = eol + 1;
  return h;
}

// The record a sidecar holds; throws naming the sidecar when it is missing or malformed.
struct Record {
  std::string kind;
  int version = 0;
  std::string digest;
  size_t bytes = 0;
};
Record read_sidecar(const std::string& path, const std::string& kind) {
  const std::string side = sidecar_path(path);
  DSP_DEMAND(file_exists(side), "'" << path << "' has no dspbench sidecar '" << side << "' and no header line"
                                    << (kind.empty() ? "" : " (expected a dspbench " + kind + " file)")
                                    << ": not written by dspbench, or its sidecar is lost");
  const nlohmann::json j = nlohmann::json::parse(read_file(side), nullptr, /*allow_exceptions=*/false);
  DSP_DEMAND(j.is_object(), "'" << side << "' (the sidecar of '" << path << "') is not a JSON object");
  auto field = [&](const char* name, bool (nlohmann::json::*is)() const noexcept) -> const nlohmann::json& {
    DSP_DEMAND(j.contains(name) && (j.at(name).*is)(),
               "'" << side << "' (the sidecar of '" << path << "') has no valid '" << name << "'");
    return j.at(name);
  };
  DSP_DEMAND(field("format", &nlohmann::json::is_string).get<std::string>() == "dspbench",
             "'" << side << "' (the sidecar of '" << path << "') is not a dspbench sidecar");
  Record r;
  r.kind = field("kind", &nlohmann::json::is_string).get<std::string>();
  const auto& version = field("version", &nlohmann::json::is_number_integer);
  DSP_DEMAND(version.get<long long>() >= 0 && version.get<long long>() < 1000000,
             "'" << side << "' (the sidecar of '" << path << "'): format version " << version.dump() << " does not exist");
  r.version = version.get<int>();
  r.digest = field("fnv1a64", &nlohmann::json::is_string).get<std::string>();
  DSP_DEMAND(r.digest.size() == 16 && r.digest.find_first_not_of("0123456789abcdef") == std::string::npos,
             "'" << side << "' (the sidecar of '" << path << "'): malformed checksum '" << r.digest << "'");
  r.bytes = field("bytes", &nlohmann::json::is_number_unsigned).get<size_t>();
  return r;
}

// The checks common to both records.
void check_kind_and_version(const std::string& path, const std::string& found, int version, const std::string& kind) {
  const int known = current_version(found);
  DSP_DEMAND(known > 0, "'" << path << "' is of unknown kind '" << found << "' (known: " << known_kinds() << ")");
  DSP_DEMAND(kind.empty() || found == kind, "'" << path << "' is a dspbench " << found << " file, expected " << kind);
  DSP_DEMAND(version <= known, "'" << path << "' is " << found << " format v" << version
                                   << ", written by a newer dspbench; this build reads up to v" << known);
  DSP_DEMAND(version >= 1, "'" << path << "': format version v" << version << " does not exist");
}

std::string check_sidecar(const std::string& text, const std::string& path, const std::string& kind, int* version) {
  const Record r = read_sidecar(path, kind);
  check_kind_and_version(path, r.kind, r.version, kind);
  DSP_DEMAND(text.size() == r.bytes, "'" << path << "' is truncated or changed: it has " << text.size()
                                         << " bytes, its sidecar '" << sidecar_path(path) << "' records " << r.bytes
                                         << " (an interrupted write? rerun what wrote it)");
  DSP_DEMAND(hex_digest(text) == r.digest, "'" << path << "' is corrupt or changed: checksum " << hex_digest(text)
                                               << " does not match its sidecar's " << r.digest << " ('"
                                               << sidecar_path(path) << "')");
  if (version) *version = r.version;
  return text;
}
}  // namespace

int current_version(const std::string& kind) {
  const auto it = kinds().find(kind);
  return it == kinds().end() ? 0 : it->second;
}

std::string seal(const std::string& kind, const std::string& body, const std::string& path) {
  const int version = current_version(kind);
  DSP_DEMAND(version > 0, "internal: unknown file kind '" << kind << "'");
  const Style s = style_for(path);
  return s.open + "dspbench " + kind + " v" + std::to_string(version) + " fnv1a64=" + hex_digest(body) + s.close +
         "\n" + body;
}

bool uses_sidecar(const std::string& path) { return ends_with(path, ".csv"); }

std::string sidecar_path(const std::string& path) { return path + ".meta.json"; }

std::string sidecar_text(const std::string& kind, const std::string& body) {
  const int version = current_version(kind);
  DSP_DEMAND(version > 0, "internal: unknown file kind '" << kind << "'");
  const nlohmann::json j = {{"format", "dspbench"}, {"kind", kind},           {"version", version},
                            {"bytes", body.size()}, {"fnv1a64", hex_digest(body)}};
  return j.dump(2) + "\n";
}

void add_sealed_files(std::vector<std::pair<std::string, std::string>>& files, const std::string& path,
                      const std::string& kind, const std::string& body) {
  if (!uses_sidecar(path)) {
    files.emplace_back(path, seal(kind, body, path));
    return;
  }
  files.emplace_back(sidecar_path(path), sidecar_text(kind, body));
  files.emplace_back(path, body);
}

void write_sealed(const std::string& path, const std::string& kind, const std::string& body) {
  std::vector<std::pair<std::string, std::string>> files;
  add_sealed_files(files, path, kind, body);
  for (const auto& [file, text] : files) write_file_atomically(file, text);
}

bool looks_sealed(const std::string& text) {
  for (const char* opener : kOpeners) {
    const std::string o = opener;
    if (text.compare(0, o.size(), o) == 0) return true;
    // A truncated header is still recognisably ours.
    if (text.size() < o.size() && o.compare(0, text.size(), text) == 0 && text.size() >= 3) return true;
  }
  return false;
}

std::string unseal(const std::string& text, const std::string& path, const std::string& kind, int* version) {
  DSP_DEMAND(!text.empty(), "'" << path << "' is empty" << (kind.empty() ? "" : " (expected a dspbench " + kind + " file)"));
  if (!looks_sealed(text) && uses_sidecar(path)) return check_sidecar(text, path, kind, version);
  DSP_DEMAND(looks_sealed(text), "'" << path << "' has no dspbench header line"
                                     << (kind.empty() ? "" : " (expected '# dspbench " + kind + " v1 ...')")
                                     << ": not written by dspbench, or its beginning is lost");
  const Header h = parse_header(text, path);
  check_kind_and_version(path, h.kind, h.version, kind);
  std::string body = text.substr(h.body_offset);
  DSP_DEMAND(hex_digest(body) == h.digest, "'" << path << "' is truncated or corrupt: checksum "
                                               << hex_digest(body) << " of its " << body.size()
                                               << " bytes does not match the header's " << h.digest);
  if (version) *version = h.version;
  return body;
}

std::string read_sealed(const std::string& path, const std::string& kind, int* version) {
  return unseal(read_file(path), path, kind, version);
}

Contents read_checked(const std::string& path, const std::string& kind) {
  const std::string text = read_file(path);
  Contents c;
  c.header_lines = looks_sealed(text) ? 1 : 0;
  c.body = unseal(text, path, kind, &c.version);
  return c;
}

bool is_newer_format(const std::string& text, const std::string& path, const std::string& kind) {
  int version = 0;
  std::string found;
  try {
    if (looks_sealed(text)) {
      const Header h = parse_header(text, path);
      found = h.kind;
      version = h.version;
    } else if (uses_sidecar(path) && file_exists(sidecar_path(path))) {
      const Record r = read_sidecar(path, kind);
      found = r.kind;
      version = r.version;
    }
  } catch (const Error&) {
    return false;  // damaged, not newer
  }
  return found == kind && version > current_version(kind);
}

std::string unseal_input(const std::string& text, const std::string& path, int* header_lines) {
  DSP_DEMAND(text.find_first_not_of(" \t\r\n") != std::string::npos, "'" << path << "' is empty");
  if (looks_sealed(text)) {
    if (header_lines) *header_lines = 1;
    return unseal(text, path, "");
  }
  if (header_lines) *header_lines = 0;
  // A CSV the suite wrote (e.g. results.csv given to `stats --scores`) is checked by its sidecar.
  if (uses_sidecar(path) && file_exists(sidecar_path(path))) return check_sidecar(text, path, "", nullptr);
  return text;
}

std::string read_input(const std::string& path, int* header_lines) {
  return unseal_input(read_file(path), path, header_lines);
}

}  // namespace dspbench::file_format
