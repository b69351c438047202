#include "sprintsim/preprocess/muscle_polynomials.hpp"

#include <algorithm>
#include <map>
#include <cmath>
#include <iomanip>
#include <optional>
#include <random>
#include <sstream>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"
#include "sprintsim/model/muscle_paths.hpp"

namespace sprintsim::preprocess {

namespace {
constexpr double kDeg = M_PI / 180.0;
bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
std::string base_name(const std::string& n) {
  if (ends_with(n, "_r") || ends_with(n, "_l")) return n.substr(0, n.size() - 2);
  return n;
}
}  // namespace

std::map<std::string, std::pair<double, double>> default_sampling_ranges(const model::ModelSpec& spec) {
  static const std::map<std::string, std::pair<double, double>> deg{
      {"hip_flexion", {-40, 120}},   {"hip_adduction", {-30, 30}},  {"hip_rotation", {-40, 40}},
      {"knee_angle", {-140, 10}},    {"ankle_angle", {-50, 40}},    {"subtalar_angle", {-30, 30}},
      {"mtp_angle", {-30, 60}},      {"lumbar_extension", {-60, 30}}, {"lumbar_bending", {-30, 30}},
      {"lumbar_rotation", {-30, 30}}, {"arm_flex", {-90, 90}},     {"arm_add", {-90, 30}},
      {"arm_rot", {-60, 60}},        {"elbow_flex", {0, 140}},     {"pro_sup", {0, 90}},
      {"wrist_flex", {-60, 60}},     {"wrist_dev", {-20, 20}}};
  std::map<std::string, std::pair<double, double>> out;
  for (const auto& c : spec.coordinates) {
    auto it = deg.find(base_name(c.name));
    double lo = it != deg.end() ? it->second.first * kDeg : c.range_min;
    double hi = it != deg.end() ? it->second.second * kDeg : c.range_max;
    lo = std::max(lo, c.range_min);
    hi = std::min(hi, c.range_max);
    if (!(hi > lo)) lo = hi = c.default_value;
    out[c.name] = {lo, hi};
  }
  return out;
}

void bind_polynomials(std::vector<muscle::MtuPolynomial>& polys, const model::ModelSpec& spec) {
  for (auto& p : polys) {
    p.coordinate_index.clear();
    for (const auto& c : p.coordinates) {
      const int i = spec.find_coordinate(c);
      if (i < 0) throw InputError("polynomial of " + p.muscle + " uses coordinate '" + c + "', which model " + spec.file + " does not have");
      p.coordinate_index.push_back(i);
    }
  }
}

namespace {
/// Eq. 78a: for an MTU of fixed path points whose plain fit misses the tolerances, the
/// segment between points on different bodies that comes shortest on the training poses
/// gets its own polynomial S ≈ d² (smooth, unlike d near its minimum), and P is fitted to
/// the rest, L − √(S + ε²). S's order is the lowest whose √(S + ε²) follows the segment
/// within a fifth of the tolerances.
template <class Search>
std::optional<muscle::MtuPolynomial> fit_with_short_segment(const model::Multibody& model, int m,
                                                            const std::vector<int>& use,
                                                            const std::vector<std::string>& names,
                                                            const Eigen::MatrixXd& Qfull, const Eigen::MatrixXd& q,
                                                            const Eigen::VectorXd& l, const Eigen::MatrixXd& r,
                                                            const PolynomialFitOptions& o, Search& search) {
  const auto& path = model.spec().muscles[static_cast<size_t>(m)].path;
  for (const auto& pt : path)
    if (pt.type != model::PathPoint::Type::Fixed) return std::nullopt;
  const Eigen::Index s = Qfull.rows(), nu = static_cast<Eigen::Index>(use.size());
  int best = -1;
  double shortest = 0;
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    if (path[k].body == path[k + 1].body) continue;
    double mn = 1e300;
    for (Eigen::Index i = 0; i < s; ++i) {
      const Eigen::VectorXd qi = Qfull.row(i).transpose();
      mn = std::min(mn, (model.calc_station_position(qi, path[k + 1].body, path[k + 1].location) -
                         model.calc_station_position(qi, path[k].body, path[k].location)).squaredNorm());
    }
    if (best < 0 || mn < shortest) {
      best = static_cast<int>(k);
      shortest = mn;
    }
  }
  if (best < 0) return std::nullopt;
  const auto& A = path[static_cast<size_t>(best)];
  const auto& B = path[static_cast<size_t>(best) + 1];
  Eigen::VectorXd d2(s);
  Eigen::MatrixXd g2(s, nu);  // −∂d²/∂q (the fit's "moment arm" rows)
  for (Eigen::Index i = 0; i < s; ++i) {
    const Eigen::VectorXd qi = Qfull.row(i).transpose();
    const Eigen::Vector3d x = model.calc_station_position(qi, B.body, B.location) - model.calc_station_position(qi, A.body, A.location);
    const Eigen::MatrixXd J = model.calc_station_jacobian(qi, B.body, B.location) - model.calc_station_jacobian(qi, A.body, A.location);
    d2[i] = x.squaredNorm();
    for (Eigen::Index j = 0; j < nu; ++j) g2(i, j) = -2.0 * x.dot(J.col(use[static_cast<size_t>(j)]));
  }
  muscle::MtuPolynomial composite;
  composite.segment_from = A.name;
  composite.segment_to = B.name;
  const double e2 = composite.segment_smoothing * composite.segment_smoothing;
  muscle::MtuPolynomial S;
  for (int order = std::min(2, o.max_order); order <= o.max_order; ++order) {  // order 1 when --max-order 1
    S = muscle::fit_polynomial(model.spec().muscles[static_cast<size_t>(m)].name, names, q, d2, g2, order);
    double el = 0, er = 0;
    for (Eigen::Index i = 0; i < s; ++i) {
      const auto v = muscle::calc_polynomial(S, q.row(i).transpose());
      const double d = std::sqrt(std::max(v.length + e2, 1e-12)), dt = std::sqrt(d2[i] + e2);
      el += (d - dt) * (d - dt);
      er += (v.dlength / (2 * d) + g2.row(i).transpose() / (2 * dt)).squaredNorm();
    }
    if (std::sqrt(el / s) <= o.length_tolerance / 5 && std::sqrt(er / (s * nu)) <= o.moment_arm_tolerance / 5) break;
  }
  // The rest, L − √(S + ε²), with r + ∂√(S + ε²)/∂q.
  Eigen::VectorXd lr = l;
  Eigen::MatrixXd rr = r;
  for (Eigen::Index i = 0; i < s; ++i) {
    const auto v = muscle::calc_polynomial(S, q.row(i).transpose());
    const double d = std::sqrt(std::max(v.length + e2, 1e-12));
    lr[i] -= d;
    rr.row(i) += (v.dlength / (2 * d)).transpose();
  }
  auto P = search(q, lr, rr);
  composite.muscle = P.muscle;
  composite.coordinates = names;
  composite.order = P.order;
  composite.exponents = P.exponents;
  composite.coefficients = P.coefficients;
  composite.samples = P.samples;
  composite.segment = {S};
  muscle::calc_polynomial_errors(composite, q, l, r, composite.length_rms, composite.moment_arm_rms,
                                 &composite.length_max, &composite.moment_arm_max);
  return composite;
}
}  // namespace

void check_polynomial_fit_options(const PolynomialFitOptions& o, const std::string& prefix, bool dash) {
  auto name = [&](std::string n) {
    if (dash) std::replace(n.begin(), n.end(), '_', '-');
    return prefix + n;
  };
  auto count = [&](const char* n, int v, int lo, int hi) {
    if (v < lo || v > hi)
      throw InputError(name(n) + " " + std::to_string(v) + ", expected an integer in [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "]");
  };
  count("samples", o.samples, 1, 1000000);
  count("validation_samples", o.validation_samples, 1, 1000000);
  count("max_order", o.max_order, 1, 16);
  for (const auto& [n, v] : {std::pair{"length_tolerance", o.length_tolerance},
                             {"moment_arm_tolerance", o.moment_arm_tolerance}, {"span_threshold", o.span_threshold}})
    if (!(std::isfinite(v) && v > 0))
      throw InputError(name(n) + " " + text::format_number(v) + ", expected a finite number > 0 [m]");
  for (const auto& [coord, r] : o.ranges)
    if (!(std::isfinite(r.first) && std::isfinite(r.second) && r.first <= r.second))
      throw InputError(name("ranges") + " of '" + coord + "': " + text::format_number(r.first) + ".." +
                       text::format_number(r.second) + ", expected finite bounds, lower <= upper");
}

namespace {

/// The first ConditionalPathPoint of `muscle` that switches inside the sampled range of one of
/// the used coordinates: its index in `use` (−1 none) and the switch value.
int find_switch(const model::ModelSpec& spec, const model::Muscle& muscle, const std::vector<int>& use,
                const std::map<std::string, std::pair<double, double>>& ranges, double& value) {
  for (const auto& pt : muscle.path) {
    if (pt.type != model::PathPoint::Type::Conditional) continue;
    for (size_t j = 0; j < use.size(); ++j) {
      if (use[j] != pt.coordinate) continue;
      const auto it = ranges.find(spec.coordinates[static_cast<size_t>(pt.coordinate)].name);
      if (it == ranges.end()) continue;
      const auto& rg = it->second;
      for (double b : {pt.range_min, pt.range_max})
        if (b > rg.first && b < rg.second) {
          value = b;
          return static_cast<int>(j);
        }
    }
  }
  return -1;
}

/// The samples on one side of the switch (q[sv] above `value` when `upper`).
void select_side(const Eigen::MatrixXd& qq, const Eigen::VectorXd& ll, const Eigen::MatrixXd& rr, int sv, double value,
                 bool upper, Eigen::MatrixXd& qo, Eigen::VectorXd& lo, Eigen::MatrixXd& ro) {
  std::vector<Eigen::Index> rows;
  for (Eigen::Index k = 0; k < qq.rows(); ++k)
    if ((qq(k, sv) > value) == upper) rows.push_back(k);
  qo.resize(static_cast<Eigen::Index>(rows.size()), qq.cols());
  ro.resize(static_cast<Eigen::Index>(rows.size()), rr.cols());
  lo.resize(static_cast<Eigen::Index>(rows.size()));
  for (size_t k = 0; k < rows.size(); ++k) {
    qo.row(static_cast<Eigen::Index>(k)) = qq.row(rows[k]);
    ro.row(static_cast<Eigen::Index>(k)) = rr.row(rows[k]);
    lo[static_cast<Eigen::Index>(k)] = ll[rows[k]];
  }
}

/// One MTU's line of the fit report.
void report_line(std::ostream& rep, const muscle::MtuPolynomial& best, const std::vector<std::string>& names) {
  rep << std::left << std::setw(22) << best.muscle << std::right << std::setw(6) << best.order << std::setw(10)
      << 1000 * best.length_rms << " /" << std::setw(7) << 1000 * best.length_max << std::setw(12)
      << 1000 * best.moment_arm_rms << " /" << std::setw(7) << 1000 * best.moment_arm_max << std::setw(10)
      << 1000 * best.validation_length_rms << " /" << std::setw(6) << 1000 * best.validation_moment_arm_rms << "   ";
  for (const auto& nn : names) rep << nn << " ";
  if (best.switch_variable >= 0)
    rep << " (two pieces, split at " << names[static_cast<size_t>(best.switch_variable)] << " = " << best.switch_value << ")";
  if (!best.segment.empty())
    rep << " (segment " << best.segment_from << "–" << best.segment_to << " as √(S + ε²), S of order "
        << best.segment.front().order << ")";
  rep << "\n";
}

}  // namespace

PolynomialFitResult fit_muscle_polynomials(const model::Multibody& model, const PolynomialFitOptions& o) {
  check_polynomial_fit_options(o);
  const auto& spec = model.spec();
  model::check_muscle_parameters(spec);
  auto ranges = default_sampling_ranges(spec);
  for (const auto& [k, v] : o.ranges) {
    if (spec.find_coordinate(k) < 0) throw InputError("sampling range for coordinate '" + k + "', which the model does not have");
    ranges[k] = v;
  }
  const int n = model.nq();
  const auto nm = static_cast<Eigen::Index>(spec.muscles.size());
  // Which coordinates any muscle may span: only those are sampled.
  std::vector<std::vector<int>> span(static_cast<size_t>(nm));
  std::vector<bool> sampled(static_cast<size_t>(n), false);
  for (Eigen::Index m = 0; m < nm; ++m) {
    span[m] = model::find_spanned_coordinates(spec, static_cast<int>(m));
    for (int c : span[m]) sampled[static_cast<size_t>(c)] = true;
  }
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto sample = [&](int count, Eigen::MatrixXd& Q, std::vector<Eigen::VectorXd>& L, std::vector<Eigen::MatrixXd>& R) {
    Q.resize(count, n);
    for (int s = 0; s < count; ++s) {
      Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
      for (int c = 0; c < n; ++c) {
        const auto& r = ranges[spec.coordinates[c].name];
        q[c] = sampled[static_cast<size_t>(c)] ? r.first + (r.second - r.first) * U(rng) : 0.0;
      }
      Q.row(s) = q.transpose();
      const auto g = model::calc_muscle_paths(model, q, Eigen::VectorXd());
      L.push_back(g.length);
      R.push_back(g.moment_arms);
    }
  };
  Eigen::MatrixXd Qt, Qv;
  std::vector<Eigen::VectorXd> Lt, Lv;
  std::vector<Eigen::MatrixXd> Rt, Rv;
  sample(o.samples, Qt, Lt, Rt);
  sample(o.validation_samples, Qv, Lv, Rv);
  PolynomialFitResult out;
  std::ostringstream rep;
  rep << std::fixed << std::setprecision(2);
  rep << "MTU polynomial fit: " << o.samples << " training and " << o.validation_samples
      << " validation poses sampled uniformly (seed " << o.seed << "); tolerance RMS length "
      << 1000 * o.length_tolerance << " mm, moment arm " << 1000 * o.moment_arm_tolerance << " mm\n";
  rep << "muscle                 order  train L rms/max [mm]  train r rms/max [mm]  valid L/r rms [mm]  coordinates\n";
  for (Eigen::Index m = 0; m < nm; ++m) {
    // Keep the coordinates whose moment arm is not negligible somewhere.
    std::vector<int> use;
    for (int c : span[m]) {
      double mx = 0;
      for (const auto& R : Rt) mx = std::max(mx, std::abs(R(m, c)));
      if (mx > o.span_threshold) use.push_back(c);
    }
    std::vector<std::string> names;
    for (int c : use) names.push_back(spec.coordinates[c].name);
    const auto local = [&](const Eigen::MatrixXd& Q, const std::vector<Eigen::VectorXd>& L,
                           const std::vector<Eigen::MatrixXd>& R, Eigen::MatrixXd& q, Eigen::VectorXd& l, Eigen::MatrixXd& r) {
      const auto s = Q.rows();
      q.resize(s, static_cast<Eigen::Index>(use.size()));
      r.resize(s, static_cast<Eigen::Index>(use.size()));
      l.resize(s);
      for (Eigen::Index k = 0; k < s; ++k) {
        l[k] = L[k][m];
        for (size_t j = 0; j < use.size(); ++j) {
          q(k, static_cast<Eigen::Index>(j)) = Q(k, use[j]);
          r(k, static_cast<Eigen::Index>(j)) = R[k](m, use[j]);
        }
      }
    };
    Eigen::MatrixXd q, r, qv, rv;
    Eigen::VectorXd l, lv;
    muscle::MtuPolynomial best;
    if (use.empty())  // the tracking problem's MTUs act through their moment arms
      throw InputError(spec.file + ": muscle '" + spec.muscles[m].name + "': its length changes with no coordinate "
                       "(moment arms below " + text::format_number(o.span_threshold) + " m in every sampled pose; "
                       "coinciding path points?), expected a muscle that spans a joint");
    {
      local(Qt, Lt, Rt, q, l, r);
      local(Qv, Lv, Rv, qv, lv, rv);
      auto search = [&](const Eigen::MatrixXd& qq, const Eigen::VectorXd& ll, const Eigen::MatrixXd& rr) {
        muscle::MtuPolynomial b;
        for (int order = 1; order <= o.max_order; ++order) {
          b = muscle::fit_polynomial(spec.muscles[m].name, names, qq, ll, rr, order);
          if (b.length_rms <= o.length_tolerance && b.moment_arm_rms <= o.moment_arm_tolerance) break;
        }
        return b;
      };
      // A ConditionalPathPoint switching inside the sampled range makes L jump there:
      // fit one polynomial on each side of the (first such) switch.
      double sval = 0;
      const int sv = find_switch(spec, spec.muscles[m], use, ranges, sval);
      bool piecewise = false;
      if (sv >= 0) {
        Eigen::MatrixXd q0, r0, q1, r1;
        Eigen::VectorXd l0, l1;
        select_side(q, l, r, sv, sval, false, q0, l0, r0);
        select_side(q, l, r, sv, sval, true, q1, l1, r1);
        if (q0.rows() > 50 && q1.rows() > 50) {
          piecewise = true;
          best = muscle::MtuPolynomial();
          best.muscle = spec.muscles[m].name;
          best.coordinates = names;
          best.switch_variable = sv;
          best.switch_value = sval;
          best.pieces = {search(q0, l0, r0), search(q1, l1, r1)};
          best.order = std::max(best.pieces[0].order, best.pieces[1].order);
          best.samples = static_cast<int>(q.rows());
          muscle::calc_polynomial_errors(best, q, l, r, best.length_rms, best.moment_arm_rms, &best.length_max,
                                         &best.moment_arm_max);
        }
      }
      if (!piecewise) best = search(q, l, r);
      const bool missed = best.length_rms > o.length_tolerance || best.moment_arm_rms > o.moment_arm_tolerance;
      if (missed && !piecewise) {
        auto with_segment = fit_with_short_segment(model, static_cast<int>(m), use, names, Qt, q, l, r, o, search);
        if (with_segment && with_segment->moment_arm_rms < best.moment_arm_rms) best = std::move(*with_segment);
      }
      muscle::calc_polynomial_errors(best, qv, lv, rv, best.validation_length_rms, best.validation_moment_arm_rms);
    }
    best.coordinate_index = use;
    report_line(rep, best, names);
    out.polynomials.push_back(std::move(best));
  }
  out.report = rep.str();
  return out;
}

}  // namespace sprintsim::preprocess

namespace sprintsim::preprocess {

// A polynomial file holds one polynomial per muscle of the model, each of
/// the model's coordinates, before anything is prepared or logged.
void check_polynomials_cover(const std::vector<muscle::MtuPolynomial>& polys, const model::ModelSpec& spec,
                             const std::string& file) {
  std::map<std::string, int> count;
  for (const auto& p : polys) {
    if (++count[p.muscle] > 1)
      throw InputError(file + ": muscle " + text::quote_token(p.muscle) + " has two polynomials, expected one per muscle");
    if (std::none_of(spec.muscles.begin(), spec.muscles.end(), [&](const auto& m) { return m.name == p.muscle; }))
      throw InputError(file + ": a polynomial for muscle " + text::quote_token(p.muscle) + ", which model " + spec.file +
                       " does not have");
    for (const auto& c : p.coordinates)
      if (spec.find_coordinate(c) < 0)
        throw InputError(file + ": the polynomial of " + text::quote_token(p.muscle) + " uses coordinate " +
                         text::quote_token(c) + ", which model " + spec.file + " does not have");
  }
  for (const auto& m : spec.muscles)
    if (!count.count(m.name))
      throw InputError(file + ": no polynomial for the model's muscle " + text::quote_token(m.name) + " (" +
                       std::to_string(polys.size()) + " of its " + std::to_string(spec.muscles.size()) +
                       " muscles have one), expected one per muscle of " + spec.file);
}

muscle::MuscleSet make_muscle_set(const model::ModelSpec& spec, std::vector<muscle::MtuPolynomial> polys,
                                  double strength_scale, double vmax, double fiber_damping,
                                  double passive_zero_length) {
  model::check_muscle_parameters(spec);
  bind_polynomials(polys, spec);
  muscle::MuscleSet s;
  s.nq = static_cast<int>(spec.coordinates.size());
  for (auto& p : polys) {
    int found = -1;
    for (size_t m = 0; m < spec.muscles.size(); ++m)
      if (spec.muscles[m].name == p.muscle) found = static_cast<int>(m);
    if (found < 0) throw InputError("polynomial for muscle '" + p.muscle + "', which model " + spec.file + " does not have");
    const auto& m = spec.muscles[static_cast<size_t>(found)];
    muscle::MuscleParameters mp;
    mp.max_isometric_force = strength_scale * m.max_isometric_force;
    mp.optimal_fiber_length = m.optimal_fiber_length;
    mp.tendon_slack_length = m.tendon_slack_length;
    mp.pennation_at_optimal = m.pennation_angle;
    mp.max_contraction_velocity = vmax;
    mp.fiber_damping = fiber_damping;
    mp.passive_zero_length = passive_zero_length;
    s.names.push_back(m.name);
    s.parameters.push_back(mp);
    s.paths.push_back(std::move(p));
  }
  muscle::prepare_muscle_set(s);
  return s;
}

}  // namespace sprintsim::preprocess
