#pragma once
// The analogue library (analog.hpp): the windows and their futures, one
// column each, in time order, searched by nanoflann's k-d tree. Private to
// the room's sources.
#include "chaostrack/predictor/analogues/analog.hpp"

#include <Eigen/Core>
#include <nanoflann.hpp>

#include <algorithm>
#include <limits>
#include <memory>
#include <vector>

namespace chaostrack::predictor {
namespace analogues_detail {
// Windows searched by hand until the tree is rebuilt: at least 64, and an
// eighth of the library, so that the rebuilds (O(N log N)) cost about as
// much per step as the hand search (O(N / 8)).
constexpr int kPendingWindows = 64;
inline int pending_limit(int live) { return std::max(kPendingWindows, live / 8); }

// The K nearest of the windows still in the library (nanoflann's result-set
// interface): the tree may still index windows dropped since its last build.
class LiveNeighbours {
public:
  LiveNeighbours(const std::vector<char> &alive, int k, std::vector<int> &index,
                 std::vector<double> &distance)
      : alive_(alive), k_(k), index_(index), distance_(distance) {
    index_.clear();
    distance_.clear();
  }
  std::size_t size() const { return index_.size(); }
  bool full() const { return static_cast<int>(index_.size()) == k_; }
  double worstDist() const {
    return full() ? distance_.back() : std::numeric_limits<double>::infinity();
  }
  bool addPoint(double d2, int i) {
    if (!alive_[static_cast<std::size_t>(i)] || d2 >= worstDist())
      return true;
    if (full()) {
      index_.pop_back();
      distance_.pop_back();
    }
    auto at = std::upper_bound(distance_.begin(), distance_.end(), d2);
    const auto offset = at - distance_.begin();
    distance_.insert(at, d2);
    index_.insert(index_.begin() + offset, i);
    return true;
  }

private:
  const std::vector<char> &alive_;
  int k_;
  std::vector<int> &index_;
  std::vector<double> &distance_;
};
} // namespace analogues_detail
using analogues_detail::LiveNeighbours;
using analogues_detail::pending_limit;

// The windows (features) and their futures, one column each, in time order;
// the first `indexed` columns are in the k-d tree, the rest searched by hand.
struct AnalogPredictor::Library {
  Library(int features, int futures, int capacity)
      : F(features, capacity), D(futures, capacity), alive(static_cast<std::size_t>(capacity), 0) {}
  Eigen::MatrixXd F, D;
  std::vector<char> alive;
  int used = 0, indexed = 0, live = 0, oldest = 0;
  long rebuilds = 0;

  // nanoflann's dataset interface.
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(indexed); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const {
    return F(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(i));
  }
  template <class Box> bool kdtree_get_bbox(Box &) const { return false; }
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Library>,
                                                   Library, -1, int>;
  std::unique_ptr<Tree> tree;

  // Drops dead columns (keeping the order) and indexes every column.
  void rebuild() {
    int to = 0;
    for (int from = 0; from < used; ++from)
      if (alive[static_cast<std::size_t>(from)]) {
        if (to != from) {
          F.col(to) = F.col(from);
          D.col(to) = D.col(from);
        }
        alive[static_cast<std::size_t>(to++)] = 1;
      }
    std::fill(alive.begin() + to, alive.end(), 0);
    used = indexed = live = to;
    oldest = 0;
    if (!tree)
      tree = std::make_unique<Tree>(static_cast<int>(F.rows()), *this,
                                    nanoflann::KDTreeSingleIndexAdaptorParams(128));
    if (indexed > 0)
      tree->buildIndex();
    ++rebuilds;
  }

  void add(const Eigen::Ref<const Eigen::VectorXd> &features,
           const Eigen::Ref<const Eigen::VectorXd> &futures, int limit,
           AnalogOptions::Forget forget) {
    if (used == F.cols())
      rebuild();
    F.col(used) = features;
    D.col(used) = futures;
    alive[static_cast<std::size_t>(used++)] = 1;
    ++live;
    if (live > limit) {
      if (forget == AnalogOptions::Forget::oldest) {
        while (!alive[static_cast<std::size_t>(oldest)])
          ++oldest;
        alive[static_cast<std::size_t>(oldest++)] = 0;
        --live;
      } else { // every other window of the older half
        int seen = 0;
        const int half = live / 2;
        for (int i = 0; i < used && seen < half; ++i)
          if (alive[static_cast<std::size_t>(i)] && seen++ % 2 == 1) {
            alive[static_cast<std::size_t>(i)] = 0;
            --live;
          }
        rebuild();
        return;
      }
    }
    if (used - indexed >= pending_limit(live))
      rebuild();
  }

  // The k nearest live windows to q: the tree's, then the pending columns'.
  void nearest(const Eigen::VectorXd &q, int k, std::vector<int> &index,
               std::vector<double> &distance) const {
    LiveNeighbours found(alive, k, index, distance);
    if (tree && indexed > 0)
      tree->findNeighbors(found, q.data(), nanoflann::SearchParams());
    for (int i = indexed; i < used; ++i)
      found.addPoint((F.col(i) - q).squaredNorm(), i);
  }
};

} // namespace chaostrack::predictor
