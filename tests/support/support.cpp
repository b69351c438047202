#include "support/support.hpp"

#include <sys/stat.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "sprintsim/model/model.hpp"

namespace sprintsim::test {

std::string data_dir() {
  const char* env = std::getenv("SPRINTSIM_DATA");
  const std::string d = env && *env ? env : SPRINTSIM_TEST_DATA_DEFAULT;
  struct stat st {};
  if (stat((d + "/dorn2012_sprint").c_str(), &st) != 0) return "";
  return d;
}
bool have_data() { return !data_dir().empty(); }
std::string data_path(const std::string& r) { return data_dir() + "/" + r; }
std::string source_path(const std::string& r) { return std::string(SPRINTSIM_SOURCE_DIR) + "/" + r; }

Eigen::MatrixXd central_difference(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                   const Eigen::VectorXd& x) {
  const double c = std::cbrt(std::numeric_limits<double>::epsilon());
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double h = c * std::max(1.0, std::abs(x[i]));
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    J.col(i) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return J;
}

RandomState random_state(const Eigen::VectorXd& q0, std::mt19937& rng, double dq, double dv, double da) {
  std::uniform_real_distribution<double> U(-1, 1);
  const Eigen::Index n = q0.size();
  RandomState s{q0, Eigen::VectorXd(n), Eigen::VectorXd(n)};
  for (Eigen::Index i = 0; i < n; ++i) {
    s.q[i] += dq * U(rng);
    s.v[i] = dv * U(rng);
    s.a[i] = da * U(rng);
  }
  return s;
}

std::map<std::string, double> reference_ik_locks() {
  std::map<std::string, double> m;
  for (const char* c : {"mtp_angle_r", "mtp_angle_l", "wrist_flex_r", "wrist_flex_l", "wrist_dev_r", "wrist_dev_l"}) m[c] = 0.0;
  m["pro_sup_r"] = m["pro_sup_l"] = 60.0 * M_PI / 180.0;
  return m;
}

double relative_error(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  return (A - B).cwiseAbs().maxCoeff() / std::max(1e-300, B.cwiseAbs().maxCoeff());
}

model::ModelSpec demo_model_with_muscles(const std::string& force_set_objects, const std::string& name) {
  std::ifstream in(source_path("data/models/sprintsim_demo.osim"));
  std::stringstream s;
  s << in.rdbuf();
  std::string xml = s.str();
  xml.insert(xml.find("<MarkerSet"), "<ForceSet><objects>" + force_set_objects + "</objects></ForceSet>");
  return model::read_osim_string(xml, name);
}

model::ModelSpec two_muscle_demo_model() {
  return demo_model_with_muscles(R"(
<Thelen2003Muscle name="vas_r"><max_isometric_force>3000</max_isometric_force><optimal_fiber_length>0.09</optimal_fiber_length>
<tendon_slack_length>0.16</tendon_slack_length><pennation_angle_at_optimal>0.05</pennation_angle_at_optimal>
<GeometryPath><PathPointSet><objects>
<PathPoint name="a"><socket_parent_frame>/bodyset/femur_r</socket_parent_frame><location>0.03 -0.2 0.02</location></PathPoint>
<PathPoint name="b"><socket_parent_frame>/bodyset/femur_r</socket_parent_frame><location>0.045 -0.40 0.0</location></PathPoint>
<PathPoint name="c"><socket_parent_frame>/bodyset/tibia_r</socket_parent_frame><location>0.04 -0.06 0.0</location></PathPoint>
</objects></PathPointSet></GeometryPath></Thelen2003Muscle>
<Thelen2003Muscle name="ham_r"><max_isometric_force>1500</max_isometric_force><optimal_fiber_length>0.1</optimal_fiber_length>
<tendon_slack_length>0.3</tendon_slack_length><pennation_angle_at_optimal>0.2</pennation_angle_at_optimal>
<GeometryPath><PathPointSet><objects>
<PathPoint name="a"><socket_parent_frame>/bodyset/pelvis</socket_parent_frame><location>-0.12 -0.1 0.07</location></PathPoint>
<PathPoint name="c"><socket_parent_frame>/bodyset/tibia_r</socket_parent_frame><location>-0.03 -0.05 0.0</location></PathPoint>
</objects></PathPointSet></GeometryPath></Thelen2003Muscle>
)",
                                 "two_muscles.osim");
}

}  // namespace sprintsim::test
