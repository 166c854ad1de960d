#include "planners/visibility_map/candidates.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

namespace vantage::planners::visibility_map {

namespace {

void add_probable_candidates(CandidateSet& set, const VisibilityMap& map, const World& belief,
                             const std::vector<std::uint8_t>& position_ok, const ProbabilityMap& probability,
                             const std::vector<std::vector<float>>& lut_detection_weight, const SearchParameters& p,
                             int view) {
  // A departure from the paper, which caps its candidates by visibility votes alone: the votes count surface
  // points, not where the target may be, so the capped set held no configuration looking at the half of the
  // room that carried half of p (we saw the robot spend 15 views rating only views of the open western half).
  // Here p itself votes: `probable_draws` draws from p (systematic sampling, so the draws spread over p's
  // support when it is flat and pile onto its peak once a detection has made one) each vote, through the
  // visibility look-up table (the voxel's visibility sphere), for every reachable configuration that sees it,
  // with its probability times p(c | v) (eq. 1 at the range); occlusions are left to the rating. The best
  // configuration of each x, y cell and pan, best first, spread apart (below), join the candidate set, which
  // the rating then judges like any other.
  if (p.probable_draws == 0 || p.probable_candidates == 0) return;
  // The offset of the systematic sample moves on each view (golden-ratio steps), so successive plans draw
  // different voxels of a flat p instead of the same lattice.
  const double offset = std::fmod(0.5 + 0.6180339887498949 * double(view), 1.0);
  const auto top = probability.systematic_sample(p.probable_draws, offset);
  if (top.empty()) return;
  const VisibilityGrid& g = map.grid();
  const std::size_t per_xyz = std::size_t(g.n_pan) * g.tilts.size(), per_xy = g.configurations_per_cell();
  // p(c | v) at the look-up table's range (to the centre of the voxel's x, y cell, so within half a cell
  // diagonal of the voxel's own), computed once per entry (lut_detection_weight), not once per draw and entry
  // (~3·10^6 per plan). A dense score array for the same reason: a hash map per entry was most of this time.
  std::vector<double> score(g.size(), 0.0);
  std::vector<std::size_t> scored;
  for (const auto& [voxel, weight] : top) {
    const Eigen::Vector3d centre = belief.centre(voxel);
    const int cx = int(std::floor((centre.x() - g.origin.x()) / g.xy_step));
    const int cy = int(std::floor((centre.y() - g.origin.y()) / g.xy_step));
    const std::vector<LutEntry>& entries = map.lut()[std::size_t(voxel.z())];
    const LutRuns& table = map.lut_runs(voxel.z());
    const std::vector<float>& weights = lut_detection_weight[std::size_t(voxel.z())];
    for (const LutRuns::Run& run : table.runs) {
      const int ix = cx + run.dx, iy = cy + run.dy;
      if (ix < 0 || iy < 0 || ix >= g.nx || iy >= g.ny) continue;
      const std::size_t xy = std::size_t(ix) * std::size_t(g.ny) + std::size_t(iy);
      const std::uint8_t* height_ok = position_ok.data() + xy * g.heights.size();
      if (std::none_of(height_ok, height_ok + g.heights.size(), [](std::uint8_t ok) { return ok; })) continue;
      const std::size_t first_cell = xy * per_xy;
      for (std::uint32_t k = run.begin; k < run.end; ++k) {
        if (!height_ok[entries[k].iz]) continue;
        const std::size_t cell = first_cell + table.slots[k];
        if (score[cell] == 0.0) scored.push_back(cell);
        score[cell] += weight * weights[k];
      }
    }
  }
  // Best configuration per x, y cell and pan: one cell may look several ways (a corner of the obstacle, seen
  // past on the left and on the right), and one best view per cell missed the way that mattered. `scored` is
  // ascending within each draw only, so ties are broken by the lower cell explicitly.
  std::unordered_map<std::size_t, std::pair<std::size_t, double>> best_of_xy_pan;
  for (const std::size_t cell : scored) {
    const double value = score[cell];
    const auto c = g.coords(cell);
    const std::size_t xy_pan = (cell / per_xy) * std::size_t(g.n_pan) + std::size_t(c[3]);
    auto [it, inserted] = best_of_xy_pan.try_emplace(xy_pan, cell, value);
    if (!inserted && (value > it->second.second || (value == it->second.second && cell < it->second.first)))
      it->second = {cell, value};
  }
  std::vector<std::pair<std::size_t, double>> ranked;
  for (const auto& [xy_pan, best] : best_of_xy_pan) ranked.push_back(best);
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
    return a.second > b.second || (a.second == b.second && a.first < b.first);
  });
  std::unordered_set<std::size_t> present;
  for (const Candidate& c : set.candidates) present.insert(c.cell);
  std::vector<std::array<int, 5>> chosen;
  for (const auto& [cell, value] : ranked) {
    if (chosen.size() >= p.probable_candidates) break;
    const auto c = g.coords(cell);
    // Spread: no two chosen within one cell in x, y that also look within one pan bin of each other.
    const bool near = std::any_of(chosen.begin(), chosen.end(), [&](const std::array<int, 5>& o) {
      const int pan_gap = std::abs(o[3] - c[3]);
      return std::max(std::abs(o[0] - c[0]), std::abs(o[1] - c[1])) < 2 && std::min(pan_gap, g.n_pan - pan_gap) < 2;
    });
    if (near) continue;
    chosen.push_back(c);
    if (!present.insert(cell).second) continue;
    set.candidates.push_back({cell, g.position(c[0], c[1], c[2]), g.pan(c[3]), g.tilts[std::size_t(c[4])], map.votes()[cell]});
  }
}

}  // namespace

std::vector<std::vector<float>> lut_detection_weights(const VisibilityMap& map, const DetectorModel& model) {
  std::vector<std::vector<float>> weights;
  for (const std::vector<LutEntry>& entries : map.lut()) {
    weights.emplace_back();
    for (const LutEntry& e : entries) weights.back().push_back(float(recognition_likelihood(e.range, model)));
  }
  return weights;
}

CandidateSet plan_candidates(const VisibilityMap& map, const World& belief, const robots::NavigationGrid& nav,
                             const std::vector<double>& nf, const ProbabilityMap& probability,
                             const std::vector<std::vector<float>>& lut_detection_weight, const SearchParameters& p,
                             int view) {
  // Reachability mask before the local maxima (a choice of ours; the paper extracts maxima over the whole
  // map). A configuration is kept when its x, y cell is reachable (by NF) and its camera (the head centre) lies
  // in a voxel it can stand in: not solid with walk_unknown, known free without. Without the mask most local
  // maxima sat in unknown space: the engine cannot rate a camera inside an unknown voxel
  // (PoseStatus::inside_unknown), A* cannot walk to an unknown cell, and those maxima suppressed their
  // reachable neighbours, so only ~10-30% of ~190 candidates were usable. Masked, the maxima lie on the
  // frontier of known space and the cap keeps the best reachable ones. The mask only zeroes votes of a copy;
  // the visibility map itself stays the paper's.
  std::vector<std::int32_t> reachable_votes = map.votes();
  const VisibilityGrid& g = map.grid();
  const std::size_t per_xyz = std::size_t(g.n_pan) * g.tilts.size();
  std::vector<std::uint8_t> position_ok(std::size_t(g.nx) * g.ny * g.heights.size(), 0);  // by index / per_xyz
  for (int ix = 0; ix < g.nx; ++ix)
    for (int iy = 0; iy < g.ny; ++iy)
      for (int iz = 0; iz < int(g.heights.size()); ++iz) {
        const Eigen::Vector3d position = g.position(ix, iy, iz);
        const auto cell = nav.cell_of(position.head<2>());
        const auto voxel = belief.voxel_at(position);
        const bool ok = cell && std::isfinite(nf[std::size_t(cell->y()) * nav.nx + cell->x()]) && voxel &&
                        (p.walk_unknown ? !belief.at(*voxel).is_solid() : belief.at(*voxel).is_free());
        const std::size_t first = g.index(ix, iy, iz, 0, 0);
        position_ok[first / per_xyz] = ok;
        if (ok) continue;
        std::fill(reachable_votes.begin() + std::ptrdiff_t(first), reachable_votes.begin() + std::ptrdiff_t(first + per_xyz), 0);
      }
  CandidateSet set = extract_candidates(g, reachable_votes, p.rotation_window, p.translation_window, p.max_candidates);
  add_probable_candidates(set, map, belief, position_ok, probability, lut_detection_weight, p, view);
  return set;
}

std::vector<Candidate> candidates_here(const VisibilityMap& map, const Eigen::Vector2d& xy) {
  const VisibilityGrid& g = map.grid();
  const int cx = int(std::floor((xy.x() - g.origin.x()) / g.xy_step));
  const int cy = int(std::floor((xy.y() - g.origin.y()) / g.xy_step));
  std::vector<Candidate> own;
  for (int iz = 0; iz < int(g.heights.size()); ++iz)
    for (int ip = 0; ip < g.n_pan; ++ip)
      for (int it = 0; it < int(g.tilts.size()); ++it) {
        const std::size_t cell = g.index(cx, cy, iz, ip, it);
        own.push_back({cell, {xy.x(), xy.y(), g.heights[std::size_t(iz)]}, g.pan(ip), g.tilts[std::size_t(it)], map.votes()[cell]});
      }
  return own;
}

}  // namespace vantage::planners::visibility_map
