#include "planners/active_classification/classification_model.h"

#include "engine/error.h"
#include "planners/active_classification/view_sphere.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ostream>
#include <stdexcept>

namespace vantage::planners::active_classification {
namespace {

// Built by append: operator+ chains on temporaries trip a false -Wrestrict in GCC 12's libstdc++.
template <typename... Parts>
std::string joined(const Parts&... parts) {
  std::string text;
  (text.append(parts), ...);
  return text;
}

std::string index_text(int value) { return std::to_string(value); }

}  // namespace

double ClassificationModel::move_cost(int from, int to) const {
  return great_circle_distance(viewpoints[from], viewpoints[to], radius) + measurement_cost;
}

void ClassificationModel::check() const {
  const auto fail = [](const std::string& what) { throw std::invalid_argument(joined("classification model: ", what)); };
  if (hypotheses.size() < 2) fail("needs at least two hypotheses");
  if (observations.empty()) fail("needs at least one observation");
  if (viewpoints.empty()) fail("needs at least one viewpoint");
  if (!(radius > 0 && std::isfinite(radius))) fail(joined("radius ", quote_number(radius), " is not > 0"));
  if (!(measurement_cost > 0 && std::isfinite(measurement_cost)))
    fail(joined("measurement cost g0 = ", quote_number(measurement_cost), " is not > 0"));
  if (!(wrong_decision_cost > 0 && std::isfinite(wrong_decision_cost)))
    fail(joined("wrong decision cost K = ", quote_number(wrong_decision_cost), " is not > 0"));
  if (occlusion_states.empty()) fail("needs at least one occlusion state (the unoccluded one)");
  const std::size_t expected = occlusion_states.size() * viewpoints.size() * hypotheses.size() * observations.size();
  if (likelihood.size() != expected)
    fail(joined("likelihood has ", std::to_string(likelihood.size()), " entries, not ζ·X·M·Z = ",
                std::to_string(expected)));
  for (int x = 0; x < viewpoint_count(); ++x)
    if (std::abs(viewpoints[x].norm() - 1.0) > 1e-9) fail(joined("viewpoint ", index_text(x), " is not a unit vector"));
  for (int o = 0; o < occlusion_count(); ++o)
    for (int x = 0; x < viewpoint_count(); ++x)
      for (int m = 0; m < hypothesis_count(); ++m) {
        const std::string row = joined("x=", index_text(x), ", m=", index_text(m), ", ζ=", index_text(o));
        double sum = 0;
        for (int z = 0; z < observation_count(); ++z) {
          const double value = p(o, x, m, z);
          if (!(value >= 0 && value <= 1))
            fail(joined("P(z=", index_text(z), " | ", row, ") = ", quote_number(value), " is not in [0, 1]"));
          sum += value;
        }
        if (std::abs(sum - 1.0) > 1e-9) fail(joined("P(· | ", row, ") sums to ", quote_number(sum), ", not 1"));
      }
}

std::string ClassificationModel::digest() const {
  // FNV-1a over the fields' bytes: a fingerprint to tell models apart, not a cryptographic hash.
  std::uint64_t hash = 14695981039346656037ull;
  const auto mix = [&hash](const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) hash = (hash ^ bytes[i]) * 1099511628211ull;
  };
  for (const auto& names : {hypotheses, observations, occlusion_states})
    for (const std::string& name : names) mix(name.c_str(), name.size() + 1);
  for (const Eigen::Vector3d& v : viewpoints) mix(v.data(), sizeof(double) * 3);
  mix(likelihood.data(), sizeof(double) * likelihood.size());
  for (const double value : {radius, measurement_cost, wrong_decision_cost}) mix(&value, sizeof value);
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

nlohmann::json to_json(const ClassificationModel& model) {
  nlohmann::json viewpoints = nlohmann::json::array();
  for (const Eigen::Vector3d& v : model.viewpoints) viewpoints.push_back({v.x(), v.y(), v.z()});
  return {{"hypotheses", model.hypotheses},
          {"observations", model.observations},
          {"occlusion_states", model.occlusion_states},
          {"viewpoints", viewpoints},
          {"radius_m", model.radius},
          {"likelihood", model.likelihood},
          {"measurement_cost", model.measurement_cost},
          {"wrong_decision_cost", model.wrong_decision_cost}};
}

ClassificationModel model_from_json(const nlohmann::json& json, const std::string& source) {
  ClassificationModel model;
  const auto field = [&](const char* name) -> const nlohmann::json& {
    if (!json.is_object() || !json.contains(name))
      throw InputError(source, 0, name, "(missing)", "a classification model field");
    return json.at(name);
  };
  try {
    model.hypotheses = field("hypotheses").get<std::vector<std::string>>();
    model.observations = field("observations").get<std::vector<std::string>>();
    model.occlusion_states = field("occlusion_states").get<std::vector<std::string>>();
    for (const auto& v : field("viewpoints")) {
      const auto xyz = v.get<std::vector<double>>();
      if (xyz.size() != 3) throw InputError(source, 0, "viewpoints", v.dump(), "three numbers per viewpoint");
      model.viewpoints.emplace_back(xyz[0], xyz[1], xyz[2]);
    }
    model.radius = field("radius_m").get<double>();
    model.likelihood = field("likelihood").get<std::vector<double>>();
    model.measurement_cost = field("measurement_cost").get<double>();
    model.wrong_decision_cost = field("wrong_decision_cost").get<double>();
  } catch (const nlohmann::json::exception& error) {
    throw InputError(source, 0, "model", error.what(), "a classification model as `vantage classify train` writes it");
  }
  try {
    model.check();
  } catch (const std::invalid_argument& error) {
    throw InputError(source, 0, "model", error.what(), "a consistent classification model");
  }
  return model;
}

Belief uniform_belief(int hypotheses) { return Belief::Constant(hypotheses, 1.0 / hypotheses); }

Eigen::VectorXd observation_probabilities(const ClassificationModel& model, const Belief& belief, int viewpoint) {
  Eigen::VectorXd probabilities = Eigen::VectorXd::Zero(model.observation_count());
  for (int m = 0; m < model.hypothesis_count(); ++m)
    if (belief[m] > 0)
      for (int z = 0; z < model.observation_count(); ++z) probabilities[z] += belief[m] * model.p(viewpoint, m, z);
  return probabilities;
}

Belief bayes_update(const ClassificationModel& model, const Belief& belief, int viewpoint, int observation,
                    int occlusion) {
  Belief posterior(belief.size());
  for (int m = 0; m < model.hypothesis_count(); ++m)
    posterior[m] = belief[m] * model.p(occlusion, viewpoint, m, observation);
  const double evidence = posterior.sum();
  if (!(evidence > 0)) return belief;
  return posterior / evidence;
}

double mutual_information(const ClassificationModel& model, const Belief& belief, int viewpoint) {
  // I(H; Z) = Σ_m Σ_z b(m) P(z|m) ln(P(z|m) / P(z)).
  const Eigen::VectorXd pz = observation_probabilities(model, belief, viewpoint);
  double information = 0;
  for (int m = 0; m < model.hypothesis_count(); ++m)
    for (int z = 0; z < model.observation_count(); ++z) {
      const double joint = belief[m] * model.p(viewpoint, m, z);
      if (joint > 0) information += joint * std::log(model.p(viewpoint, m, z) / pz[z]);
    }
  return information;
}

Decision best_decision(const ClassificationModel& model, const Belief& belief) {
  Decision decision;
  belief.maxCoeff(&decision.hypothesis);
  decision.expected_cost = model.wrong_decision_cost * (1.0 - belief[decision.hypothesis]);
  return decision;
}

void write_pomdpx(const ClassificationModel& model, int start_viewpoint, std::ostream& out, double discount) {
  const int X = model.viewpoint_count(), M = model.hypothesis_count(), Z = model.observation_count();
  const auto view = [](int x) { return joined("v", index_text(x)); };
  const auto number = [](double value) { return quote_number(value); };
  out << "<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>\n"
      << "<pomdpx version=\"1.0\" id=\"vantage_classify\" xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"pomdpx.xsd\">\n"
      << "<Description>Active object classification (vantage classify): hypotheses hidden, viewpoint observed. "
         "Rewards are negated costs: move = great-circle distance + g0, wrong decision = K.</Description>\n"
      << "<Discount>" << number(discount) << "</Discount>\n<Variable>\n"
      << "<StateVar vnamePrev=\"hypothesis_0\" vnameCurr=\"hypothesis_1\" fullyObs=\"false\"><ValueEnum>";
  for (int m = 0; m < M; ++m) out << (m ? " " : "") << "h" << m;
  out << "</ValueEnum></StateVar>\n<StateVar vnamePrev=\"view_0\" vnameCurr=\"view_1\" fullyObs=\"true\"><ValueEnum>";
  for (int x = 0; x < X; ++x) out << view(x) << " ";
  out << "done</ValueEnum></StateVar>\n<ObsVar vname=\"detector\"><ValueEnum>";
  for (int z = 0; z < Z; ++z) out << (z ? " " : "") << "z" << z;
  out << "</ValueEnum></ObsVar>\n<ActionVar vname=\"action\"><ValueEnum>";
  for (int x = 0; x < X; ++x) out << "move_" << view(x) << " ";
  for (int m = 0; m < M; ++m) out << (m ? " " : "") << "decide_h" << m;
  out << "</ValueEnum></ActionVar>\n<RewardVar vname=\"cost\"/>\n</Variable>\n";

  out << "<InitialStateBelief>\n<CondProb><Var>hypothesis_0</Var><Parent>null</Parent><Parameter type=\"TBL\">"
         "<Entry><Instance>-</Instance><ProbTable>uniform</ProbTable></Entry></Parameter></CondProb>\n"
      << "<CondProb><Var>view_0</Var><Parent>null</Parent><Parameter type=\"TBL\"><Entry><Instance>-</Instance>"
         "<ProbTable>";
  for (int x = 0; x <= X; ++x) out << (x ? " " : "") << (x == start_viewpoint ? "1" : "0");
  out << "</ProbTable></Entry></Parameter></CondProb>\n</InitialStateBelief>\n";

  // Transitions: the hypothesis never changes; a move goes to its viewpoint, a decision (or anything after one) to
  // "done".
  out << "<StateTransitionFunction>\n<CondProb><Var>hypothesis_1</Var><Parent>hypothesis_0</Parent>"
         "<Parameter type=\"TBL\"><Entry><Instance>- -</Instance><ProbTable>identity</ProbTable></Entry>"
         "</Parameter></CondProb>\n<CondProb><Var>view_1</Var><Parent>action view_0</Parent><Parameter type=\"TBL\">\n";
  const auto row_to = [&](int target) {
    std::string row;
    for (int x = 0; x <= X; ++x) {
      if (x) row += ' ';
      row += x == target ? '1' : '0';
    }
    return row;
  };
  for (int a = 0; a < X + M; ++a) {
    const std::string action = a < X ? joined("move_", view(a)) : joined("decide_h", index_text(a - X));
    for (int from = 0; from <= X; ++from) {
      const int target = (a < X && from < X) ? a : X;
      out << "<Entry><Instance>" << action << " " << (from < X ? view(from) : "done") << " -</Instance><ProbTable>"
          << row_to(target) << "</ProbTable></Entry>\n";
    }
  }
  out << "</Parameter></CondProb>\n</StateTransitionFunction>\n";

  // Observations depend on where the sensor now stands and on the hypothesis; in "done" they carry nothing.
  out << "<ObsFunction>\n<CondProb><Var>detector</Var><Parent>view_1 hypothesis_1</Parent><Parameter type=\"TBL\">\n";
  for (int x = 0; x < X; ++x)
    for (int m = 0; m < M; ++m) {
      out << "<Entry><Instance>" << view(x) << " h" << m << " -</Instance><ProbTable>";
      for (int z = 0; z < Z; ++z) out << (z ? " " : "") << number(model.p(x, m, z));
      out << "</ProbTable></Entry>\n";
    }
  out << "<Entry><Instance>done * -</Instance><ProbTable>1";
  for (int z = 1; z < Z; ++z) out << " 0";
  out << "</ProbTable></Entry>\n</Parameter></CondProb>\n</ObsFunction>\n";

  out << "<RewardFunction>\n<Func><Var>cost</Var><Parent>action view_0 hypothesis_0</Parent><Parameter type=\"TBL\">\n";
  for (int from = 0; from < X; ++from) {
    for (int to = 0; to < X; ++to)
      out << "<Entry><Instance>move_" << view(to) << " " << view(from) << " *</Instance><ValueTable>"
          << number(to == from ? -10 * model.wrong_decision_cost : -model.move_cost(from, to))
          << "</ValueTable></Entry>\n";
    for (int d = 0; d < M; ++d)
      for (int m = 0; m < M; ++m)
        out << "<Entry><Instance>decide_h" << d << " " << view(from) << " h" << m << "</Instance><ValueTable>"
            << number(d == m ? 0.0 : -model.wrong_decision_cost) << "</ValueTable></Entry>\n";
  }
  out << "<Entry><Instance>* done *</Instance><ValueTable>0</ValueTable></Entry>\n"
      << "</Parameter></Func>\n</RewardFunction>\n</pomdpx>\n";
}

}  // namespace vantage::planners::active_classification
