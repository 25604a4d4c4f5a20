// The renderer's BSDFs (materials.h) and the public Fresnel and material-name helpers (render.h).
#include "render/materials.h"

#include "probe/core/error.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace probe {

MaterialKind parse_material(const std::string& name) {
  if (name == "lambert") return MaterialKind::kLambert;
  if (name == "mirror") return MaterialKind::kMirror;
  if (name == "ggx") return MaterialKind::kGgx;
  if (name == "dielectric") return MaterialKind::kDielectric;
  throw UsageError("unknown material \"" + name + "\" (lambert, mirror, ggx, dielectric)");
}

double fresnel_dielectric(double cos_i, double eta_i, double eta_t) {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  const double sin_t2 = (eta_i / eta_t) * (eta_i / eta_t) * (1 - cos_i * cos_i);
  if (sin_t2 >= 1) return 1;
  const double cos_t = std::sqrt(1 - sin_t2);
  const double rs = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
  const double rp = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t);
  return (rs * rs + rp * rp) / 2;
}

namespace render_detail {

void Material::eval(const Vec3& n, const Vec3& wo, const Vec3& wi, bool inside, Rgb* f_cos, double* pdf) const {
  *f_cos = grey(0);
  *pdf = 0;
  const double ci = n.dot(wi), co = n.dot(wo);
  if (co <= 0) return;
  if (kind == MaterialKind::kDielectric) return eval_dielectric(n, wo, wi, inside, ci, co, f_cos, pdf);
  if (ci <= 0) return;
  if (kind == MaterialKind::kLambert) {
    *f_cos = grey(albedo / kPi * ci);
    *pdf = ci / kPi;
  } else if (kind == MaterialKind::kTable) {
    double sg, th, ph;
    brdf_coordinates(n, wi, wo, &sg, &th, &ph);
    const Rgb b = table->eval(sg, th, ph);
    for (int c = 0; c < 3; ++c) (*f_cos)[c] = b[c] / kPi * ci;
    *pdf = table_sampler->pdf(n, wo, wi);
  } else if (kind == MaterialKind::kGgx) {
    const Vec3 h = (wi + wo).normalized();
    const double ch = n.dot(h), oh = wo.dot(h);
    if (ch <= 0 || oh <= 0) return;
    const double d = ggx_d(ch);
    *f_cos = grey(schlick(wi.dot(h)) * d * ggx_g1(ci) * ggx_g1(co) / (4 * co));
    *pdf = d * ch / (4 * oh);
  }
}

void Material::eval_dielectric(const Vec3& n, const Vec3& wo, const Vec3& wi, bool inside, double ci, double co, Rgb* f_cos,
                     double* pdf) const {
  if (ci == 0) return;
  double eo, et;
  media(inside, &eo, &et);
  if (ci > 0) {
    const Vec3 h = (wi + wo).normalized();
    const double ch = n.dot(h), oh = wo.dot(h);
    if (ch <= 0 || oh <= 0) return;
    const double f = fresnel_dielectric(oh, eo, et), d = ggx_d(ch);
    *f_cos = grey(f * d * ggx_g1(ci) * ggx_g1(co) / (4 * co));
    *pdf = f * d * ch / (4 * oh);
    return;
  }
  Vec3 h = wo * eo + wi * et;  // the generalised half vector (Walter eq. 16), up to sign
  if (!(h.length() > 1e-12)) return;
  h.normalize();
  if (n.dot(h) < 0) h = -h;
  const double ch = n.dot(h), oh = wo.dot(h), ih = wi.dot(h);
  if (ch <= 0 || oh <= 0 || ih >= 0) return;  // each direction on its own side of the microfacet
  const double f = fresnel_dielectric(oh, eo, et), d = ggx_d(ch), g = ggx_g1(co) * ggx_g1(-ci);
  const double den = eo * oh + et * ih;
  if (!(den * den > 0)) return;
  *f_cos = grey(-ih * oh / co * eo * eo * (1 - f) * g * d / (den * den));
  *pdf = (1 - f) * d * ch * et * et * -ih / (den * den);  // D(h)(n·h) |dω_h / dω_i|
}

Rgb Material::sample(const Vec3& n, const Vec3& wo, bool inside, Rng& rng, Vec3* wi, double* pdf) const {
  const double u1 = rng.uniform(), u2 = rng.uniform();
  *pdf = 0;
  if (kind == MaterialKind::kTable) {
    if (n.dot(wo) <= 0 || !table_sampler->sample(n, wo, u1, u2, wi)) return grey(0);
    Rgb fc;
    eval(n, wo, *wi, inside, &fc, pdf);
    if (!(*pdf > 0)) return grey(0);
    return {fc[0] / *pdf, fc[1] / *pdf, fc[2] / *pdf};
  }
  if (kind == MaterialKind::kLambert) {
    *wi = cosine_direction(n, u1, u2);
    const double z = std::sqrt(std::max(0.0, 1 - u1));
    *pdf = z / kPi;
    if (!(z > 0) || n.dot(wo) <= 0) return grey(0);
    return grey(albedo);
  }
  if (kind == MaterialKind::kMirror) {
    *wi = reflect(wo, n);
    return grey(albedo);
  }
  double cos_h;
  const Vec3 h = ggx_normal(n, u1, u2, &cos_h);
  const double oh = wo.dot(h), co = n.dot(wo);
  if (oh <= 0 || co <= 0) return grey(0);
  if (kind == MaterialKind::kGgx) {
    *wi = reflect(wo, h);
    const double ci = n.dot(*wi);
    if (ci <= 0) return grey(0);
    *pdf = ggx_d(cos_h) * cos_h / (4 * oh);
    return grey(schlick(wi->dot(h)) * ggx_g1(ci) * ggx_g1(co) * oh / (co * cos_h));
  }
  double eo, et;
  media(inside, &eo, &et);
  const double f = fresnel_dielectric(oh, eo, et);
  if (rng.uniform() < f) {
    *wi = reflect(wo, h);
    const double ci = n.dot(*wi);
    if (ci <= 0) return grey(0);
    *pdf = f * ggx_d(cos_h) * cos_h / (4 * oh);
    return grey(ggx_g1(ci) * ggx_g1(co) * oh / (co * cos_h));
  }
  const double eta = eo / et, cos_t = std::sqrt(std::max(0.0, 1 - eta * eta * (1 - oh * oh)));
  *wi = (h * (eta * oh - cos_t) - wo * eta).normalized();
  const double ci = n.dot(*wi), ih = wi->dot(h);
  if (ci >= 0 || ih >= 0) return grey(0);
  const double den = eo * oh + et * ih;
  *pdf = (1 - f) * ggx_d(cos_h) * cos_h * et * et * -ih / (den * den);
  return grey(ggx_g1(co) * ggx_g1(-ci) * oh * eo * eo / (co * cos_h * et * et));
}

}  // namespace render_detail
}  // namespace probe
