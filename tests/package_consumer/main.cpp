// Loads the installed VS060 model, solves IK for a pose and checks one solution by FK.
#include <ikswitch/model/arm.hpp>

#include <iostream>

int main() {
  ikswitch::Arm arm(std::string(URDF_DIR) + "/denso_vs060.urdf", "base_link", "tcp");
  Eigen::VectorXd q(6);
  q << 0.1, 0.2, 0.9, -0.3, 0.5, 0.7;
  const auto T = arm.fk(q);
  const auto sols = arm.ik(T);
  double worst = 0;
  for (const auto& s : sols) worst = std::max(worst, (arm.fk(s).matrix() - T.matrix()).cwiseAbs().maxCoeff());
  std::cout << sols.size() << " IK solutions, worst FK residual " << worst << "\n";
  return (!sols.empty() && worst < 1e-9) ? 0 : 1;
}
