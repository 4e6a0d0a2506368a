// `petune export --format c-header`: the design's constants as a C header
// (one struct per follower), with the system matrices, the graph, the
// trigger rule and the simulation options, and a provenance comment.
#include <algorithm>
#include <sstream>

#include "c_format.hpp"
#include "petune/codegen/c_export.hpp"

namespace petune::codegen {
namespace {

using nlohmann::json;
using internal::CommentSafe;

using internal::CMatrix;
using internal::CNumber;
using internal::CVector;

// Provenance lines of the comment: the source run, its metrics and
// certificate margins where known, then the whole record.
std::string Provenance(const json& p) {
  std::ostringstream os;
  if (p.contains("source")) os << " * source: " << p["source"].get<std::string>() << "\n";
  if (p.contains("petune_version")) os << " * petune " << p["petune_version"].dump() << "\n";
  for (const char* key : {"metrics", "certificate_margins"}) {
    if (!p.contains(key) || !p[key].is_object()) continue;
    os << " * " << key << ":";
    for (const auto& [k, v] : p[key].items()) os << " " << k << " = " << v.dump() << ";";
    os << "\n";
  }
  return CommentSafe(os.str() + " * record: " + p.dump() + "\n");
}

}  // namespace

std::string DesignCHeader(const Problem& problem, const json& provenance) {
  std::ostringstream os;
  const Design& d = problem.design;
  const System& sys = problem.system;
  const SimulationOptions& o = problem.simulation;
  os << "/* PET controller design constants exported by petune.\n"
     << Provenance(provenance) << " */\n"
     << "#ifndef PETUNE_DESIGN_H\n#define PETUNE_DESIGN_H\n\n"
     << "#define PETUNE_FOLLOWER_COUNT " << d.followers.size() << "\n\n"
     << "/* Design-wide constants: mu1, mu2 (eq:5-1-1, eq:6-1), kappa (eq:5), PETM-A\n"
     << " * sampling period T [s] (eq:10-1), PETM-C on/off. */\n"
     << "typedef struct {\n  double mu1, mu2, kappa, T;\n  int petm_c;\n} petune_design_t;\n"
     << "static const petune_design_t petune_design = {" << CNumber(d.mu1) << ", " << CNumber(d.mu2)
     << ", " << CNumber(d.kappa) << ", " << CNumber(d.T) << ", " << (d.petm_c ? 1 : 0) << "};\n\n"
     << "/* Options (problem file `simulation`): PETM-A rule (eq:26; 1 = \"and\", 0 = \"or\"),\n"
     << " * observer input with PETM-C (1 = omega as eq:11 reads, 0 = the applied u),\n"
     << " * PETM-B signal (1 = y_m, Appendix E eq:17-2-2; 0 = psi, eq:17-2), RK4 step, horizon. "
        "*/\n"
     << "#define PETUNE_TRIGGER_RULE_AND " << (o.trigger_rule == TriggerRule::kAnd ? 1 : 0) << "\n"
     << "#define PETUNE_OBSERVER_INPUT_OMEGA "
     << (o.observer_input == ObserverInput::kOmega ? 1 : 0) << "\n"
     << "#define PETUNE_PETM_B_OUTPUT " << (o.petm_b_signal == PetmBSignal::kOutput ? 1 : 0) << "\n"
     << "#define PETUNE_MAX_STEP " << CNumber(o.max_step) << "\n"
     << "#define PETUNE_HORIZON " << CNumber(o.horizon) << "\n\n"
     << "/* Graph (followers numbered from 1): leader_to = {i : a_i0 = 1};\n"
     << " * edges {j, i}: follower i receives from follower j (a_ij = 1). */\n"
     << "#define PETUNE_LEADER_TO_COUNT " << sys.graph.leader_to.size() << "\n"
     << "static const int petune_leader_to[" << std::max<std::size_t>(1, sys.graph.leader_to.size())
     << "] = {";
  for (std::size_t k = 0; k < sys.graph.leader_to.size(); ++k)
    os << (k ? ", " : "") << sys.graph.leader_to[k];
  if (sys.graph.leader_to.empty()) os << "0";
  os << "};\n#define PETUNE_EDGE_COUNT " << sys.graph.edges.size() << "\n"
     << "static const int petune_edges[" << std::max<std::size_t>(1, sys.graph.edges.size())
     << "][2] = {";
  for (std::size_t k = 0; k < sys.graph.edges.size(); ++k)
    os << (k ? ", " : "") << "{" << sys.graph.edges[k][0] << ", " << sys.graph.edges[k][1] << "}";
  if (sys.graph.edges.empty()) os << "{0, 0}";
  os << "};\n\n/* Leader v' = S v (eq:1), v(0). */\n"
     << "#define PETUNE_NV " << sys.nv() << "\n"
     << "static const double petune_leader_S[" << sys.nv() << "][" << sys.nv()
     << "] = " << CMatrix(sys.leader.S) << ";\n"
     << "static const double petune_leader_v0[" << sys.nv() << "] = " << CVector(sys.leader.v0)
     << ";\n";
  for (std::size_t i = 0; i < d.followers.size(); ++i) {
    const FollowerDesign& f = d.followers[i];
    const std::string t = "petune_follower" + std::to_string(i + 1) + "_t";
    os << "\n/* Follower " << i + 1 << ": K (" << f.K.rows() << "x" << f.K.cols() << "), L ("
       << f.L.rows() << "x" << f.L.cols() << "), sigma, rho, sensor period Ts [s], PETM-A/B/C "
       << "thresholds. */\n"
       << "typedef struct {\n  double K[" << f.K.rows() << "][" << f.K.cols() << "];\n"
       << "  double L[" << f.L.rows() << "][" << f.L.cols() << "];\n"
       << "  double sigma, rho, Ts;\n  double iota_S, gamma_S, iota_v, gamma_v, iota_S_bar, iota_v_bar;\n"
       << "  double iota_psi, gamma_psi, iota_psi_bar;\n"
       << "  double iota_omega, gamma_omega, iota_omega_bar;\n} " << t << ";\n"
       << "static const " << t << " petune_follower" << i + 1 << " = {" << CMatrix(f.K) << ", "
       << CMatrix(f.L) << ", " << CNumber(f.sigma) << ", " << CNumber(f.rho) << ", "
       << CNumber(f.Ts) << ", " << CNumber(f.iota_S) << ", " << CNumber(f.gamma_S) << ", "
       << CNumber(f.iota_v) << ", " << CNumber(f.gamma_v) << ", " << CNumber(f.iota_S_bar) << ", "
       << CNumber(f.iota_v_bar) << ", " << CNumber(f.iota_psi) << ", "
       << CNumber(f.gamma_psi) << ", " << CNumber(f.iota_psi_bar) << ", " << CNumber(f.iota_omega)
       << ", " << CNumber(f.gamma_omega) << ", " << CNumber(f.iota_omega_bar) << "};\n";
    if (i < sys.followers.size()) {
      const FollowerModel& m = sys.followers[i];
      const std::string mt = "petune_follower" + std::to_string(i + 1) + "_model_t";
      const auto dims = [](const Eigen::MatrixXd& x) {
        std::ostringstream text;
        text << "[" << std::max<Eigen::Index>(1, x.rows()) << "]["
             << std::max<Eigen::Index>(1, x.cols()) << "]";
        return text.str();
      };
      os << "/* Follower " << i + 1 << "'s model (eq:2-1, eq:2, eq:2-2): x' = A x + B u + E v,\n"
         << " * e = C x + D u + F v, y_m = Cm x + Dm u + Fm v; x(0) = x0. */\n"
         << "typedef struct {\n  double A" << dims(m.A) << ", B" << dims(m.B) << ", C" << dims(m.C)
         << ", D" << dims(m.D) << ", E" << dims(m.E) << ", F" << dims(m.F) << ";\n  double Cm"
         << dims(m.Cm) << ", Dm" << dims(m.Dm) << ", Fm" << dims(m.Fm) << ";\n  double x0["
         << std::max<Eigen::Index>(1, m.x0.size()) << "];\n} " << mt << ";\n"
         << "static const " << mt << " petune_follower" << i + 1 << "_model = {" << CMatrix(m.A)
         << ", " << CMatrix(m.B) << ", " << CMatrix(m.C) << ", " << CMatrix(m.D) << ", "
         << CMatrix(m.E) << ", " << CMatrix(m.F) << ", " << CMatrix(m.Cm) << ", " << CMatrix(m.Dm)
         << ", " << CMatrix(m.Fm) << ", " << CVector(m.x0) << "};\n";
    }
  }
  os << "\n#endif /* PETUNE_DESIGN_H */\n";
  return os.str();
}

}  // namespace petune::codegen
