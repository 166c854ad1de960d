// Viewpoints on the sphere around an object (paper 004): the sensor sits on a sphere of fixed radius centred on the
// object and looks at its centre, so a viewpoint is a unit direction from the object to the sensor (world frame,
// z up). The nominal observation model is trained on a fine sphere (128 directions, all around); planning moves
// over a coarse set on the upper hemisphere (42 directions, never under the table).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace vantage::planners::active_classification {

// n directions spread evenly over the whole sphere (a Fibonacci lattice: equal-area bands, golden-angle turns).
std::vector<Eigen::Vector3d> sphere_directions(int n);

// n directions spread evenly over the upper hemisphere at elevations in [min_elevation, π/2): the Fibonacci
// lattice of the band between those elevations, so that the sensor never looks from under the table.
std::vector<Eigen::Vector3d> hemisphere_directions(int n, double min_elevation);

// The great-circle distance between two unit directions on a sphere of the given radius (m).
double great_circle_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius = 1.0);

// The index of the direction in `directions` nearest to `direction` (largest dot product; the first on a tie).
int nearest_direction(const std::vector<Eigen::Vector3d>& directions, const Eigen::Vector3d& direction);

// `direction` turned by `angle` (rad) about the world z axis: a viewpoint in the world turned into the frame of an
// object of yaw `-angle`.
Eigen::Vector3d turned_about_z(const Eigen::Vector3d& direction, double angle);

}  // namespace vantage::planners::active_classification
