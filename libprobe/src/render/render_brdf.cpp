// Tabulated BRDFs (render_brdf.h).
#include "probe/render/render_brdf.h"

#include "probe/core/error.h"
#include "probe/core/limits.h"
#include "probe/core/text_file.h"
#include "probe/core/math.h"

#include "render/materials.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace probe {

namespace {

// Index k and weight t of x on an increasing grid (clamped): value = (1−t) g[k] + t g[k+1].
void locate(const std::vector<double>& g, double x, std::size_t* k, double* t) {
  if (g.size() == 1 || x <= g.front()) { *k = 0; *t = 0; return; }
  if (x >= g.back()) { *k = g.size() - 2; *t = 1; return; }
  const std::size_t hi = static_cast<std::size_t>(std::upper_bound(g.begin(), g.end(), x) - g.begin());
  *k = hi - 1;
  *t = (x - g[hi - 1]) / (g[hi] - g[hi - 1]);
}

}  // namespace

std::array<double, 3> BrdfTable::eval(double s, double th, double ph) const {
  std::size_t ks, kt, kp;
  double ts, tt, tp;
  locate(sigma_deg, s, &ks, &ts);
  locate(theta_deg, th, &kt, &tt);
  locate(phi_deg, ph, &kp, &tp);
  const std::size_t nt = theta_deg.size(), np = phi_deg.size();
  std::array<double, 3> out{0, 0, 0};
  for (int a = 0; a < 2; ++a) {
    const std::size_t is = std::min(ks + a, sigma_deg.size() - 1);
    const double ws = a ? ts : 1 - ts;
    if (ws == 0) continue;
    for (int b = 0; b < 2; ++b) {
      const std::size_t it = std::min(kt + b, nt - 1);
      const double wt = b ? tt : 1 - tt;
      if (wt == 0) continue;
      for (int c = 0; c < 2; ++c) {
        const std::size_t ip = std::min(kp + c, np - 1);
        const double w = ws * wt * (c ? tp : 1 - tp);
        if (w == 0) continue;
        const float* v = rgb.data() + 3 * ((is * nt + it) * np + ip);
        for (int ch = 0; ch < 3; ++ch) out[ch] += w * v[ch];
      }
    }
  }
  return out;
}

namespace {

// Mirror direction m of w about n and the frame about m: e1 in the plane of incidence towards
// the normal, e2 = m × e1.
void mirror_frame(const Vec3& n, const Vec3& w, Vec3* m, Vec3* e1, Vec3* e2) {
  const double c = std::clamp(n.dot(w), -1.0, 1.0);
  *m = n * (2 * c) - w;
  *e1 = n - *m * n.dot(*m);
  if (e1->length() < 1e-9) {  // normal incidence: the plane of incidence is undefined
    const Vec3 a = std::abs(n.x) > 0.9 ? Vec3(0, 1, 0) : Vec3(1, 0, 0);
    *e1 = a - *m * a.dot(*m);
  }
  e1->normalize();
  *e2 = m->cross(*e1);
}

}  // namespace

void brdf_coordinates(const Vec3& n, const Vec3& wi, const Vec3& wo, double* sigma, double* theta, double* phi) {
  *sigma = std::acos(std::clamp(n.dot(wi), -1.0, 1.0)) * kRad;
  Vec3 m, e1, e2;
  mirror_frame(n, wi, &m, &e1, &e2);
  *theta = std::acos(std::clamp(m.dot(wo), -1.0, 1.0)) * kRad;
  double p = std::atan2(wo.dot(e2), wo.dot(e1)) * kRad;
  if (p < 0) p += 360;
  *phi = p;
}

BrdfSampler::BrdfSampler(const BrdfTable& t) : t_(t) {
  const std::size_t ns = t.sigma_deg.size(), nt = t.theta_deg.size(), np = t.phi_deg.size();
  rows_.resize(ns);
  auto lum = [&](std::size_t s, std::size_t a, std::size_t b) {
    const float* v = t.rgb.data() + 3 * ((s * nt + a) * np + b);
    return (static_cast<double>(v[0]) + v[1] + v[2]) / 3;
  };
  for (std::size_t s = 0; s < ns; ++s) {
    Row& r = rows_[s];
    if (nt < 2 || np < 2) continue;
    double floor = 1e300;
    for (std::size_t a = 0; a < nt; ++a)
      for (std::size_t b = 0; b < np; ++b) floor = std::min(floor, lum(s, a, b));
    // Energies (∫ B dΩ over the lobe's cells) of the part above the floor and of the floor;
    // the floor's ∫ over the hemisphere of the cosine-sampled part is π (∫ cos dΩ, B / π · π).
    double sum = 0;
    r.cdf.resize((nt - 1) * (np - 1));
    for (std::size_t a = 0; a + 1 < nt; ++a)
      for (std::size_t b = 0; b + 1 < np; ++b) {
        const double mean = (lum(s, a, b) + lum(s, a + 1, b) + lum(s, a, b + 1) + lum(s, a + 1, b + 1)) / 4 - floor;
        const double omega = (std::cos(t.theta_deg[a] / kRad) - std::cos(t.theta_deg[a + 1] / kRad)) *
                             (t.phi_deg[b + 1] - t.phi_deg[b]) / kRad;
        sum += std::max(0.0, mean) * omega;
        r.cdf[a * (np - 1) + b] = sum;
      }
    if (sum > 0) {
      for (double& c : r.cdf) c /= sum;
      r.cdf.back() = 1;
      r.lobe = sum / (sum + std::max(0.0, floor) * kPi);
    }
  }
}

std::size_t BrdfSampler::row_of(double sigma_deg) const {
  std::size_t k;
  double f;
  locate(t_.sigma_deg, sigma_deg, &k, &f);
  return std::min(f < 0.5 ? k : k + 1, t_.sigma_deg.size() - 1);
}

double BrdfSampler::lobe_probability(double sigma_o_deg) const { return rows_[row_of(sigma_o_deg)].lobe; }

bool BrdfSampler::sample(const Vec3& n, const Vec3& wo, double u1, double u2, Vec3* wi) const {
  const double so = std::acos(std::clamp(n.dot(wo), -1.0, 1.0)) * kRad;
  const Row& r = rows_[row_of(so)];
  if (u1 >= r.lobe) {  // the cosine, u1 rescaled
    u1 = (u1 - r.lobe) / (1 - r.lobe);
    *wi = render_detail::cosine_direction(n, u1, u2);  // as the analytic Lambert's
    return 1 - u1 > 0;
  }
  u1 /= r.lobe;
  const std::size_t np = t_.phi_deg.size();
  const std::size_t cell = std::min<std::size_t>(
      static_cast<std::size_t>(std::upper_bound(r.cdf.begin(), r.cdf.end(), u1) - r.cdf.begin()), r.cdf.size() - 1);
  const double lo = cell ? r.cdf[cell - 1] : 0.0, hi = r.cdf[cell];
  const double rem = hi > lo ? std::clamp((u1 - lo) / (hi - lo), 0.0, 1.0) : 0.5;  // a fresh uniform
  const std::size_t a = cell / (np - 1), b = cell % (np - 1);
  const double c0 = std::cos(t_.theta_deg[a] / kRad), c1 = std::cos(t_.theta_deg[a + 1] / kRad);
  const double ct = c0 + (c1 - c0) * rem, st = std::sqrt(std::max(0.0, 1 - ct * ct));
  const double phi = (t_.phi_deg[b] + (t_.phi_deg[b + 1] - t_.phi_deg[b]) * u2) / kRad;
  Vec3 m, e1, e2;
  mirror_frame(n, wo, &m, &e1, &e2);
  *wi = m * ct + e1 * (st * std::cos(phi)) + e2 * (st * std::sin(phi));
  return n.dot(*wi) > 0;
}

double BrdfSampler::pdf(const Vec3& n, const Vec3& wo, const Vec3& wi) const {
  const double ci = n.dot(wi);
  if (ci <= 0) return 0.0;
  double so, th, ph;
  brdf_coordinates(n, wo, wi, &so, &th, &ph);  // wi about the mirror direction of wo
  const Row& r = rows_[row_of(so)];
  double p = (1 - r.lobe) * ci / kPi;
  if (r.lobe > 0 && th >= t_.theta_deg.front() && th <= t_.theta_deg.back() && ph >= t_.phi_deg.front() &&
      ph <= t_.phi_deg.back()) {
    const std::size_t np = t_.phi_deg.size();
    std::size_t a, b;
    double fa, fb;
    locate(t_.theta_deg, th, &a, &fa);
    locate(t_.phi_deg, ph, &b, &fb);
    const std::size_t cell = a * (np - 1) + b;
    const double pc = r.cdf[cell] - (cell ? r.cdf[cell - 1] : 0.0);
    const double omega = (std::cos(t_.theta_deg[a] / kRad) - std::cos(t_.theta_deg[a + 1] / kRad)) *
                         (t_.phi_deg[b + 1] - t_.phi_deg[b]) / kRad;
    if (omega > 0) p += r.lobe * pc / omega;
  }
  return p;
}

BrdfTable parse_brdf_table(const std::string& text, const std::string& path) {
  std::istringstream in(text);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    lines.push_back(line);
  }
  if (lines.empty() || lines[0].rfind("probe-brdf/1", 0) != 0)
    throw DataError(path, "not a probe-brdf/1 table (first line must be \"probe-brdf/1\")");
  if (lines.size() < 4) throw DataError(path, "missing the sigma_deg, theta_deg and phi_deg lines");
  BrdfTable t;
  auto grid = [&](const std::string& l, const char* name, double max, std::vector<double>* g) {
    std::istringstream ls(l);
    std::string key;
    ls >> key;
    if (key != name) throw DataError(path, std::string("expected the line \"") + name + " ...\", found \"" + key + "\"");
    for (double v; ls >> v;) g->push_back(v);
    if (!ls.eof()) throw DataError(path, std::string(name) + ": not a number");
    if (g->empty()) throw DataError(path, std::string(name) + ": no values");
    for (std::size_t k = 0; k < g->size(); ++k) {
      if (!((*g)[k] >= 0 && (*g)[k] <= max)) throw DataError(path, std::string(name) + ": values must be within [0, " + std::to_string(static_cast<int>(max)) + "]");
      if (k && !((*g)[k] > (*g)[k - 1])) throw DataError(path, std::string(name) + ": values must increase");
    }
  };
  grid(lines[1], "sigma_deg", 90, &t.sigma_deg);
  grid(lines[2], "theta_deg", 180, &t.theta_deg);
  grid(lines[3], "phi_deg", 360, &t.phi_deg);
  const std::size_t n = t.sigma_deg.size() * t.theta_deg.size() * t.phi_deg.size();
  if (lines.size() - 4 != n)
    throw DataError(path, "expected " + std::to_string(n) + " value lines (sigma x theta x phi), found " +
                              std::to_string(lines.size() - 4));
  t.rgb.reserve(3 * n);
  for (std::size_t k = 4; k < lines.size(); ++k) {
    std::istringstream ls(lines[k]);
    double r, g, b;
    std::string extra;
    if (!(ls >> r >> g >> b) || (ls >> extra))
      throw DataError(path, "value line " + std::to_string(k - 3) + ": expected \"R G B\"");
    for (double v : {r, g, b})
      if (!(std::isfinite(v) && v >= 0)) throw DataError(path, "value line " + std::to_string(k - 3) + ": values must be finite and >= 0");
    t.rgb.push_back(static_cast<float>(r));
    t.rgb.push_back(static_cast<float>(g));
    t.rgb.push_back(static_cast<float>(b));
  }
  return t;
}

BrdfTable read_brdf_table(const std::string& path) {
  return parse_brdf_table(read_text_file(path, kMaxTextBytes), path);
}

std::string dump_brdf_table(const BrdfTable& t, const std::string& comment) {
  std::ostringstream o;
  o.precision(9);
  o << "probe-brdf/1\n";
  if (!comment.empty()) o << "# " << comment << "\n";
  o << "# values: pi x BRDF (Lambert of albedo rho = rho), phi fastest, then theta, then sigma\n";
  auto grid = [&](const char* name, const std::vector<double>& g) {
    o << name;
    for (double v : g) o << ' ' << v;
    o << '\n';
  };
  grid("sigma_deg", t.sigma_deg);
  grid("theta_deg", t.theta_deg);
  grid("phi_deg", t.phi_deg);
  for (std::size_t k = 0; k + 2 < t.rgb.size(); k += 3) o << t.rgb[k] << ' ' << t.rgb[k + 1] << ' ' << t.rgb[k + 2] << '\n';
  return o.str();
}

BrdfTable make_brdf_table(const std::string& kind, double albedo, double roughness) {
  if (kind != "lambert" && kind != "paint") throw UsageError("unknown table kind \"" + kind + "\" (lambert, paint)");
  BrdfTable t;
  for (int s = 0; s <= 90; s += 10) t.sigma_deg.push_back(s);
  // ϑ: 0, then steps that halve towards the mirror direction from 180/1024° up, but no wider
  // than a quarter of the lobe (w / 4) out to 5 w, where interpolating the lobe linearly
  // between nodes holds its energy to ~1 %; doubling again beyond.
  const double fine = std::max(180.0 / 1024, roughness * kRad / 4), lobe_end = 5 * roughness * kRad;
  t.theta_deg = {0.0};
  double v = 180.0 / 1024;
  while (v < 180) {
    t.theta_deg.push_back(std::round(v * 1e4) / 1e4);  // 0.0001°: written and read back exactly
    const double step = v < fine ? v : (v < lobe_end ? fine : v);  // doubling, even, doubling
    v += step;
  }
  t.theta_deg.push_back(180);
  for (int p = 0; p <= 360; p += 30) t.phi_deg.push_back(p);
  const double w = roughness;
  for (double s : t.sigma_deg)
    for (double th : t.theta_deg)
      for (double ph : t.phi_deg) {
        (void)s;
        (void)ph;
        std::array<double, 3> v{albedo, albedo, albedo};
        if (kind == "paint") {
          const double x = th / kRad;
          const double lobe = 0.5 * albedo * std::exp(-x * x / (2 * w * w)) / (2 * w * w);
          v = {0.30 * albedo + lobe, 0.03 * albedo + lobe, 0.03 * albedo + lobe};
        }
        for (double c : v) t.rgb.push_back(static_cast<float>(c));
      }
  return t;
}

}  // namespace probe
