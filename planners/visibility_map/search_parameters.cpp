#include "planners/visibility_map/search_parameters.h"

namespace vantage::planners::visibility_map {

ParameterSet declare_parameters(SearchParameters& p) {
  ParameterSet s("search parameters");
  s.number("lambda_dp", p.lambda_dp, Range::at_least(0), "", "Weight of the detection probability DP (eq. 3)")
      .number("lambda_ni", p.lambda_ni, Range::at_least(0), "", "Weight of the new information NI (eq. 3)")
      .number("lambda_mc", p.lambda_mc, Range::at_least(0), "", "Weight of the movement cost MC (eq. 3)")
      .integer("max_views", p.max_views, 1, 100000, "", "Views before giving up")
      .flag("keep_going", p.keep_going, "Go on exploring after the target is found, up to max_views")
      .seed("seed", p.seed, "Seed of the stereo noise and the simulated detector")
      .number("found_threshold", p.found_threshold, Range::left_open(0, 1), "",
              "Found when the p mass within one voxel of the most probable voxel reaches this")
      .integer("target_id", p.target_id, 1, 65535, "", "Landmark id of the target")
      // Below 2 cm the 5-D map of a room holds billions of cells (and the look-up table with it).
      .number("xy_step", p.xy_step, Range::closed(0.02, 2.0), "m", "Visibility map x, y step")
      .angle("orientation_step_deg", p.orientation_step, Range::left_open(1, 90), "Visibility map pan and tilt step")
      .integer("translation_window", p.translation_window, 1, 99, "cells",
               "Local-maxima window in x, y, z (1 keeps every non-zero configuration)", Parity::odd)
      .integer("rotation_window", p.rotation_window, 1, 99, "bins", "Local-maxima window in pan and tilt", Parity::odd)
      .count("max_candidates", p.max_candidates, 1, 10000000, "", "Candidate cap by votes")
      .count("probable_draws", p.probable_draws, 0, 10000000, "",
             "Draws from the target probability that vote for candidates aimed at it (0: none)")
      .count("probable_candidates", p.probable_candidates, 0, 10000000, "",
             "Candidates aimed at the target probability added to the visibility-map ones (0: none)")
      .integer("rating_width", p.rating_width, 4, 4096, "px", "Width of the rating camera (the stereo field of view)")
      .integer("rating_height", p.rating_height, 4, 4096, "px", "Height of the rating camera")
      .flag("rate_all", p.rate_all,
            "Rate every candidate with occlusion instead of bounding first (same choice, slower; for comparison)")
      .number("alpha_pan", p.alpha_pan, Range::at_least(0), "1/rad^2", "MC: weight of the head's pan change")
      .number("alpha_tilt", p.alpha_tilt, Range::at_least(0), "1/rad^2", "MC: weight of the head's tilt change")
      .number("alpha_waist", p.alpha_waist, Range::at_least(0), "1/rad", "MC: weight of a waist turn")
      .choice("mc_units", p.mc_units, {{"si", SearchParameters::McUnits::si}, {"paper", SearchParameters::McUnits::paper}},
              "Units of MC: si (metres walked, radians) or paper (navigation cells of 5 cm, degrees; the alphas' units "
              "then read per cell and per degree)")
      .number("alpha_nf", p.alpha_nf, Range::at_least(0), "1/m", "MC: weight of the walked distance (navigation function)")
      .number("detection_probability", p.detection_probability, Range::left_open(0, 1), "",
              "P_d of the detector model (the Bayes update's)")
      .number("false_rate", p.false_rate, Range::closed(0, 1), "1/view", "False detections per view of the detector model")
      .number("location_sigma", p.location_sigma, Range::above(0), "m", "Spread of a detection's position")
      .integer("detector_min_pixels", p.detector_min_pixels, 1, 1000000, "px",
               "Target points within the recognition range for the target to count as seen")
      .flag("detector_misses", p.detector_misses,
            "The simulated detector misses a target it sees with probability 1 - P_d*eq1(range), as the Bayes update "
            "assumes (=false: it never misses one in view)")
      .choice("prior", p.prior, {{"support", SearchParameters::Prior::support}, {"uniform", SearchParameters::Prior::uniform}},
              "Presence prior: support (from the surfaces in the robot's own map) or uniform")
      .number("prior_layer_height", p.prior_layer_height, Range::above(0), "m",
              "Presence prior: how far above (and across) a support surface found in the map an object may reach")
      .number("prior_layer_weight", p.prior_layer_weight, Range::above(0), "",
              "Presence prior: weight of that layer's voxels against any other non-free voxel")
      .number("prior_object_weight", p.prior_object_weight, Range::above(0), "",
              "Presence prior: weight of an occupied voxel of something small resting on a support (while "
              "prior_object_mass is 0)")
      .number("prior_object_mass", p.prior_object_mass, Range::at_least(0), "",
              "Presence prior: > 0 gives each object found in the map this weight in all, shared among its voxels, "
              "in place of prior_object_weight per voxel (0: per voxel)")
      .number("prior_plane_area", p.prior_plane_area, Range::above(0), "m^2",
              "Presence prior: support area at one height that makes it a plane running on under unknown space")
      .integer("stereo_stride", p.stereo_stride, 1, 64, "px", "Every n-th pixel of the head images becomes a stereo ray")
      .flag("walk_unknown", p.walk_unknown, "Plan walks through unknown cells (a safety stop ends them at obstacles)")
      .integer("max_replans_per_view", p.max_replans_per_view, 0, 100, "",
               "Plans after a walk cut short by the safety stop, before the view is taken anyway")
      .number("start_x", p.start_x, Range::any(), "m", "Start position x")
      .number("start_y", p.start_y, Range::any(), "m", "Start position y")
      .angle("start_yaw_deg", p.start_yaw, Range::closed(-360, 360), "Start heading (the waist yaw)")
      .angle("start_tilt_deg", p.start_tilt, Range::closed(-90, 90), "Start head tilt (positive looks down)")
      .number("start_free_radius", p.start_free_radius, Range::above(0), "m",
              "Half side of the square around the start the robot knows to be free");
  return s;
}

PresencePrior presence_prior(const SearchParameters& p) {
  if (p.prior == SearchParameters::Prior::uniform) return {p.prior_layer_height, 1.0, 1.0, p.prior_plane_area};
  return {p.prior_layer_height, p.prior_layer_weight, p.prior_object_weight, p.prior_plane_area, p.prior_object_mass};
}

DetectorModel detector_model(const SearchParameters& p, double min_range, double max_range) {
  DetectorModel model;
  model.detection_probability = p.detection_probability;
  model.false_rate = p.false_rate;
  model.simulate_misses = p.detector_misses;
  model.location_sigma = p.location_sigma;
  model.min_pixels = p.detector_min_pixels;
  model.min_range = min_range;
  model.max_range = max_range;
  return model;
}

}  // namespace vantage::planners::visibility_map
