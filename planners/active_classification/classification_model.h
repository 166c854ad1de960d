// The decision problem of active object classification (paper 004), as a POMDP with a fully observed viewpoint:
// the hidden state is one of M hypotheses (the object of interest at one of several yaws, or absent), which never
// changes; the sensor stands at one of X planning viewpoints on the view sphere; a measurement from viewpoint x
// yields a detector output z with probability P(z | x, m) (the observation model h, histograms of the detector's
// real outputs: observation_model.h); moving from x to x' and measuring costs g(x, x') = great-circle
// distance + g0, and deciding for hypothesis d when m is true costs K·[d ≠ m].
//
// A measurement needs a move (x' ≠ x): the same view again would see the same occluders and the same surfaces, but
// the model takes successive observations as independent given the hypothesis, and a planner allowed to stay would
// "learn" from repeating one view what it cannot.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include <iosfwd>
#include <string>
#include <vector>

namespace vantage::planners::active_classification {

struct ClassificationModel {
  std::vector<std::string> hypotheses;      // M names ("yaw_0", …, "yaw_300", "absent")
  std::vector<std::string> observations;    // Z names of the detector's outputs
  // The occlusion states ζ of a measured point cloud (the paper's cuts: "none", "left", "right", "top", "bottom");
  // the first is the unoccluded one, which planning assumes for every future view.
  std::vector<std::string> occlusion_states = {"none"};
  std::vector<Eigen::Vector3d> viewpoints;  // X planning viewpoints: unit directions from the object to the sensor
  double radius = 1.0;                      // of the view sphere (m): great-circle distances scale with it
  std::vector<double> likelihood;           // P(z | x, m, ζ) at [((ζ·X + x)·M + m)·Z + z]; rows sum to 1
  double measurement_cost = 1.0;            // g0
  double wrong_decision_cost = 75.0;        // K (the paper's value)

  int hypothesis_count() const { return static_cast<int>(hypotheses.size()); }
  int observation_count() const { return static_cast<int>(observations.size()); }
  int viewpoint_count() const { return static_cast<int>(viewpoints.size()); }
  int occlusion_count() const { return static_cast<int>(occlusion_states.size()); }
  // P(z | x, m) of an unoccluded view, and P(z | x, m, ζ).
  double p(int x, int m, int z) const { return p(0, x, m, z); }
  double p(int occlusion, int x, int m, int z) const {
    return likelihood[((static_cast<std::size_t>(occlusion) * viewpoints.size() + x) * hypotheses.size() + m) *
                          observations.size() +
                      z];
  }
  // g(x, x') = great-circle distance + g0 (x' = x gives g0, though no strategy measures twice in a row there).
  double move_cost(int from, int to) const;

  // Throws std::invalid_argument naming the first broken rule: sizes, probabilities in [0, 1], rows summing to 1,
  // costs (K > 0, g0 > 0), unit viewpoints.
  void check() const;
  // A digest of everything a policy depends on (hypotheses, observations, viewpoints, h, costs): a policy records
  // the digest of the model it was solved for, and is refused with another.
  std::string digest() const;
};

nlohmann::json to_json(const ClassificationModel& model);
// Throws InputError naming `source` and the field when the JSON does not hold a valid model.
ClassificationModel model_from_json(const nlohmann::json& json, const std::string& source);

// A belief: the probability of each hypothesis (sums to 1).
using Belief = Eigen::VectorXd;
Belief uniform_belief(int hypotheses);

// P(z | b, x) for every z.
Eigen::VectorXd observation_probabilities(const ClassificationModel& model, const Belief& belief, int viewpoint);
// Bayes' rule after observing z from viewpoint x in occlusion state ζ. An observation the model gives probability 0
// under every hypothesis the belief allows teaches nothing the model can express: the belief is returned unchanged.
Belief bayes_update(const ClassificationModel& model, const Belief& belief, int viewpoint, int observation,
                    int occlusion = 0);
// I(H; Z | x) in nats: what a measurement from x is expected to teach.
double mutual_information(const ClassificationModel& model, const Belief& belief, int viewpoint);

struct Decision {
  int hypothesis = 0;      // the most probable hypothesis (the first on a tie)
  double expected_cost = 0;  // K·(1 − p(hypothesis)): the expected cost of deciding now
};
Decision best_decision(const ClassificationModel& model, const Belief& belief);

// The model in POMDPX (the XML format of APPL/SARSOP), for an outside solver to cross-check (unoccluded views, as
// planning assumes): rewards are negated
// costs; after a decision the viewpoint variable enters an absorbing state "done" that costs nothing. POMDPX needs
// a discount below 1 where this problem is undiscounted and ends with the decision: `discount` close to 1 changes
// values little. Staying where the sensor stands is not an action here: its move costs 10·K.
void write_pomdpx(const ClassificationModel& model, int start_viewpoint, std::ostream& out, double discount = 0.9999);

}  // namespace vantage::planners::active_classification
