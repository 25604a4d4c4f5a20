// The gazetteer (data/gazetteer/gazetteer.tsv.gz, written by scripts/make-gazetteer.py): loaded
// once into memory, every name and alternate name indexed by the hash of its folded form.
#include "probe/core/error.h"
#include "probe/capture/place.h"

#include "core/data_paths.h"
#include "capture/place_internal.h"

#include <libdeflate.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <sys/stat.h>
#include <unordered_map>
#include <unordered_set>

namespace probe {
namespace {

std::string read_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f)
    throw IoError(kExitNoInput, path,
                  std::string("cannot open the gazetteer: ") + std::strerror(errno) +
                      " (set PROBE_GAZETTEER to a gazetteer file)");
  std::string data;
  struct stat st {};
  if (::fstat(fileno(f), &st) == 0 && st.st_size > 0) data.reserve(static_cast<std::size_t>(st.st_size));
  char buf[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) data.append(buf, n);
  const bool failed = std::ferror(f);
  std::fclose(f);
  if (failed) throw IoError(kExitIo, path, "cannot read the gazetteer");
  return data;
}

// A gzip file (RFC 1952) in one member, as make-gazetteer.py writes it; plain text is returned as is.
std::string inflate_if_gzip(std::string raw, const std::string& path) {
  if (raw.size() < 2 || static_cast<unsigned char>(raw[0]) != 0x1F || static_cast<unsigned char>(raw[1]) != 0x8B)
    return raw;
  if (raw.size() < 18) throw DataError(path, "truncated gzip file");
  // Why: the trailer's ISIZE is the uncompressed size modulo 2^32 (RFC 1952 §2.3.1).
  const auto* t = reinterpret_cast<const unsigned char*>(raw.data() + raw.size() - 4);
  const std::size_t size = t[0] | (t[1] << 8) | (t[2] << 16) | (static_cast<std::size_t>(t[3]) << 24);
  // Why: deflate cannot expand more than 1032:1, so a larger ISIZE is a corrupt trailer (and
  // would otherwise allocate gigabytes).
  if (size > 1032 * raw.size()) throw DataError(path, "corrupt gzip trailer");
  std::string out(size, '\0');
  libdeflate_decompressor* d = libdeflate_alloc_decompressor();
  if (!d) throw std::bad_alloc();
  std::size_t actual = 0;
  const auto r = libdeflate_gzip_decompress(d, raw.data(), raw.size(), out.data(), out.size(), &actual);
  libdeflate_free_decompressor(d);
  if (r != LIBDEFLATE_SUCCESS || actual != size) throw DataError(path, "corrupt gzip data");
  return out;
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t b = 0;
  while (true) {
    const auto e = s.find(sep, b);
    out.push_back(s.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b));
    if (e == std::string_view::npos) break;
    b = e + 1;
  }
  return out;
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  return std::string(s.substr(b, s.find_last_not_of(" \t") - b + 1));
}

template <typename T>
bool parse_number(std::string_view s, T* v) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  return ec == std::errc() && end == s.data() + s.size();
}

std::uint64_t fnv1a(std::string_view s) {
  std::uint64_t h = 1469598103934665603ull;
  for (char c : s) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h;
}
// Why: FNV's low bits are weak; the splitmix64 finaliser spreads them over the table.
std::uint64_t mix(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// Stable LSD radix sort on bits 32..63 (three passes of 11, 11 and 10 bits).
void radix_sort_high32(std::vector<std::uint64_t>& v) {
  std::vector<std::uint64_t> tmp(v.size());
  for (const auto& [shift, bits] : {std::pair{32, 11}, std::pair{43, 11}, std::pair{54, 10}}) {
    const std::uint64_t mask = (std::uint64_t{1} << bits) - 1;
    std::vector<std::size_t> start(mask + 2, 0);
    for (std::uint64_t x : v) ++start[((x >> shift) & mask) + 1];
    for (std::size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
    for (std::uint64_t x : v) tmp[start[(x >> shift) & mask]++] = x;
    v.swap(tmp);
  }
}

std::string with_commas(long n) {
  std::string s = std::to_string(n);
  for (int i = static_cast<int>(s.size()) - 3; i > 0; i -= 3) s.insert(static_cast<std::size_t>(i), ",");
  return s;
}

}  // namespace

struct Gazetteer::Data {
  struct Row {
    std::string_view name, country_code, admin1, time_zone, alternates;
    double latitude = 0.0, longitude = 0.0;
    long population = 0, geonames_id = 0;
  };
  std::string path;
  std::string text;  // the whole table; rows point into it
  std::vector<Row> rows;
  // Every distinct folded name of every place as (32-bit key << 32 | row), sorted. Keys may
  // collide; match() confirms each candidate by folding its names again.
  std::vector<std::uint64_t> index;
  std::unordered_map<std::string, std::string> country_of_key;  // folded name/code/alias → ISO
  std::unordered_map<std::string, std::string> country_name;    // ISO → name
  std::unordered_map<std::string, std::string> admin1_name;     // "US\tIL" → folded "illinois"
  std::unordered_set<std::string> admin1_keys;                  // every folded code and name

  static std::uint32_t key(std::string_view folded) { return static_cast<std::uint32_t>(mix(fnv1a(folded)) >> 32); }
  std::vector<std::uint32_t> lookup(std::string_view folded) const {
    const std::uint64_t k = static_cast<std::uint64_t>(key(folded)) << 32;
    std::vector<std::uint32_t> out;
    for (auto it = std::lower_bound(index.begin(), index.end(), k); it != index.end() && (*it >> 32) == (k >> 32); ++it)
      out.push_back(static_cast<std::uint32_t>(*it));
    return out;
  }
  bool known_qualifier(const std::string& q) const { return country_of_key.count(q) || admin1_keys.count(q); }
  bool qualifier_matches(const std::string& q, const Row& r) const {
    if (auto c = country_of_key.find(q); c != country_of_key.end() && c->second == r.country_code) return true;
    if (!r.admin1.empty() && fold_place_name(r.admin1) == q) return true;
    const auto a = admin1_name.find(std::string(r.country_code) + "\t" + std::string(r.admin1));
    return a != admin1_name.end() && a->second == q;
  }
  Place place(const Row& r) const {
    Place p;
    p.name = std::string(r.name);
    p.country_code = std::string(r.country_code);
    if (auto c = country_name.find(p.country_code); c != country_name.end()) p.country = c->second;
    p.admin1 = std::string(r.admin1);
    p.latitude_deg = r.latitude;
    p.longitude_deg = r.longitude;
    p.time_zone = std::string(r.time_zone);
    p.population = r.population;
    p.geonames_id = r.geonames_id;
    return p;
  }
};

std::string default_gazetteer_path() {
  return data_paths::first_existing_file(data_paths::current().gazetteer);
}

const Gazetteer& Gazetteer::instance() {
  static std::mutex mutex;
  static std::unique_ptr<Gazetteer> shared;
  std::lock_guard<std::mutex> lock(mutex);
  if (!shared) shared = std::make_unique<Gazetteer>(default_gazetteer_path());
  return *shared;
}

Gazetteer::Gazetteer(const std::string& path) {
  auto d = std::make_shared<Data>();
  d->path = path;
  d->text = inflate_if_gzip(read_file(path), path);
  const std::string_view text = d->text;
  if (text.rfind("# probe-tools gazetteer 1\n", 0) != 0)
    throw DataError(path, "not a probe-tools gazetteer (its first line must be \"# probe-tools gazetteer 1\")");

  std::size_t names = 0;
  std::size_t line_no = 0;
  d->rows.reserve(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')));
  for (std::size_t b = 0; b < text.size();) {
    auto e = text.find('\n', b);
    if (e == std::string_view::npos) e = text.size();
    const std::string_view line = text.substr(b, e - b);
    b = e + 1;
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    const auto f = split(line, '\t');
    auto bad = [&](const std::string& why) {
      return DataError(path, "line " + std::to_string(line_no) + ": " + why);
    };
    if (f[0] == "P") {
      Data::Row r;
      if (f.size() != 10) throw bad("a place needs 10 tab-separated fields, not " + std::to_string(f.size()));
      r.name = f[2];
      r.country_code = f[5];
      r.admin1 = f[6];
      r.time_zone = f[8];
      r.alternates = f[9];
      if (!parse_number(f[1], &r.geonames_id) || !parse_number(f[3], &r.latitude) ||
          !parse_number(f[4], &r.longitude) || !parse_number(f[7], &r.population) || r.name.empty() ||
          !(r.latitude >= -90.0 && r.latitude <= 90.0) || !(r.longitude >= -180.0 && r.longitude <= 180.0))
        throw bad("malformed place");
      d->rows.push_back(r);
      names += 1 + static_cast<std::size_t>(std::count(r.alternates.begin(), r.alternates.end(), ',')) +
               !r.alternates.empty();
    } else if (f[0] == "C") {
      if (f.size() != 5 || f[1].size() != 2) throw bad("malformed country");
      const std::string iso(f[1]);
      d->country_name[iso] = std::string(f[3]);
      for (std::string_view k : {f[1], f[2], f[3]}) d->country_of_key.emplace(fold_place_name(k), iso);
      if (!f[4].empty())
        for (std::string_view a : split(f[4], ',')) d->country_of_key.emplace(fold_place_name(a), iso);
    } else if (f[0] == "A") {
      if (f.size() != 4) throw bad("malformed first-level division");
      const std::string name = fold_place_name(f[3]);
      d->admin1_name[std::string(f[1]) + "\t" + std::string(f[2])] = name;
      d->admin1_keys.insert(name);
    } else {
      throw bad("unknown record type \"" + std::string(f[0]) + "\"");
    }
  }
  if (d->rows.empty()) throw DataError(path, "the gazetteer has no places");

  // Why: inserting 350,000 names into a hash table costs a cache miss each (~70 ms); appending
  // them and radix-sorting by key is sequential and takes a few milliseconds.
  d->index.reserve(names);
  std::vector<std::uint32_t> seen;  // the keys of one place's names so far
  std::string folded;
  for (std::uint32_t i = 0; i < d->rows.size(); ++i) {
    const Data::Row& r = d->rows[i];
    if (!r.admin1.empty()) d->admin1_keys.insert(fold_place_name(r.admin1));
    seen.clear();
    auto add = [&](std::string_view name) {
      fold_place_name_into(name, &folded);
      const std::uint32_t k = Data::key(folded);
      if (std::find(seen.begin(), seen.end(), k) != seen.end()) return;
      seen.push_back(k);
      d->index.push_back(static_cast<std::uint64_t>(k) << 32 | i);
    };
    add(r.name);
    for (std::size_t p = 0; !r.alternates.empty() && p <= r.alternates.size();) {
      const std::size_t e = std::min(r.alternates.find(',', p), r.alternates.size());
      add(r.alternates.substr(p, e - p));
      p = e + 1;
    }
  }
  radix_sort_high32(d->index);
  data_ = std::move(d);
}

std::size_t Gazetteer::size() const { return data_->rows.size(); }
const std::string& Gazetteer::path() const { return data_->path; }

std::vector<PlaceMatch> Gazetteer::match(const std::string& query) const {
  const Data& d = *data_;
  std::vector<std::string> parts;
  for (std::string_view p : split(query, ','))
    if (std::string t = trim(p); !t.empty()) parts.push_back(std::move(t));
  if (parts.empty()) throw UsageError("empty place name");

  // Why: a few GeoNames names hold commas ("Misato, Saitama"), so the longest leading run of
  // parts that names a place is the name; the parts after it are qualifiers.
  for (std::size_t k = parts.size(); k >= 1; --k) {
    std::string name = parts[0];
    for (std::size_t i = 1; i < k; ++i) name += ", " + parts[i];
    const std::string key = fold_place_name(name);
    if (key.empty()) continue;
    std::vector<PlaceMatch> out;
    std::vector<std::uint32_t> rows = d.lookup(key);
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    std::vector<std::string> qualifiers;
    for (std::size_t i = k; i < parts.size(); ++i) qualifiers.push_back(fold_place_name(parts[i]));
    bool any = false;
    for (std::uint32_t i : rows) {
      const Data::Row& r = d.rows[i];
      // Confirms the hash's match (and says which name it was).
      PlaceMatch m;
      if (fold_place_name(r.name) == key) {
        m.matched_name = std::string(r.name);
        m.primary_name = true;
      } else if (!r.alternates.empty()) {
        for (std::string_view a : split(r.alternates, ','))
          if (fold_place_name(a) == key) {
            m.matched_name = std::string(a);
            break;
          }
      }
      if (m.matched_name.empty()) continue;
      any = true;
      if (!std::all_of(qualifiers.begin(), qualifiers.end(),
                       [&](const std::string& q) { return d.qualifier_matches(q, r); }))
        continue;
      m.place = d.place(r);
      out.push_back(std::move(m));
    }
    if (!any) continue;
    for (std::size_t i = 0; i < qualifiers.size(); ++i)
      if (!d.known_qualifier(qualifiers[i]))
        throw UsageError("place \"" + query + "\": \"" + parts[k + i] +
                         "\" names no country or first-level division in the gazetteer");
    std::sort(out.begin(), out.end(), [](const PlaceMatch& a, const PlaceMatch& b) {
      if (a.place.population != b.place.population) return a.place.population > b.place.population;
      if (a.primary_name != b.primary_name) return a.primary_name;
      return a.place.geonames_id < b.place.geonames_id;
    });
    return out;
  }
  return {};
}

std::vector<Place> Gazetteer::find(const std::string& query) const {
  std::vector<Place> out;
  for (PlaceMatch& m : match(query)) out.push_back(std::move(m.place));
  return out;
}

Place resolve_place(const std::string& query) {
  if (auto p = parse_coordinates(query)) return *p;
  return Gazetteer::instance().resolve(query);
}

Place Gazetteer::resolve(const std::string& query) const {
  const Gazetteer& g = *this;
  const std::vector<PlaceMatch> m = g.match(query);
  const bool qualified = query.find(',') != std::string::npos;
  if (m.empty()) {
    std::string hint;
    if (qualified) {
      const std::string name = trim(query.substr(0, query.find(',')));
      std::vector<std::string> where;
      for (const PlaceMatch& c : g.match(name))
        if (std::find(where.begin(), where.end(), c.place.country_code) == where.end())
          where.push_back(c.place.country_code);
      if (!where.empty()) {
        hint = "; there is a \"" + name + "\" in";
        for (std::size_t i = 0; i < where.size() && i < 10; ++i) hint += (i ? ", " : " ") + where[i];
      }
    }
    throw UsageError("no place \"" + query + "\" in the gazetteer (GeoNames cities of 15,000+ people" +
                     std::string(qualified ? ", by name, country and division" : "") + ")" + hint +
                     "; give coordinates instead");
  }
  if (m.size() == 1) return m[0].place;
  if (qualified) {
    const auto primary = std::count_if(m.begin(), m.end(), [](const PlaceMatch& c) { return c.primary_name; });
    if (primary == 1)
      return std::find_if(m.begin(), m.end(), [](const PlaceMatch& c) { return c.primary_name; })->place;
  }
  // Why: a name shared by a capital and small towns ("Moscow", "Paris", "London") means the
  // capital to almost everyone; a factor of 10 keeps real ties (Springfield) ambiguous.
  if (m[0].place.population >= 10 * m[1].place.population) return m[0].place;
  std::string list;
  for (std::size_t i = 0; i < m.size() && i < 10; ++i) {
    const Place& p = m[i].place;
    list += std::string(i ? "; " : " ") + "\"" + place_label(p) + "\" (" + with_commas(p.population) + ")";
  }
  if (m.size() > 10) list += "; ...";
  throw UsageError("place \"" + query + "\": " + std::to_string(m.size()) +
                   " places match; say which (name, country, division):" + list);
}

}  // namespace probe
