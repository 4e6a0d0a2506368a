// The tied space of petune pareto's first stage (docs/pareto.md): every
// per-follower parameter that covers all followers with one width becomes
// one shared variable.
#include "tied_space.hpp"

#include <algorithm>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace petune::tuning::internal {

TiedMap TieFollowers(const ParameterSpace& full) {
  std::vector<std::vector<std::size_t>> source;
  Vector lower, upper;
  const int N = full.base().system.N();
  // Names are "name", "name[w]", "name.i" or "name.i[w]" (ParameterSpace).
  struct Parsed {
    std::string parameter, index;
  };
  std::vector<Parsed> parsed;
  std::map<std::string, std::map<std::string, int>> width_by_follower;
  for (const std::string& n : full.names()) {
    const std::size_t dot = n.find('.'), bracket = n.find('[');
    Parsed p;
    p.parameter = n.substr(0, std::min(dot, bracket));
    p.index = bracket == std::string::npos ? "" : n.substr(bracket);
    const std::string follower =
        dot == std::string::npos ? "" : n.substr(dot + 1, std::min(bracket, n.size()) - dot - 1);
    ++width_by_follower[p.parameter][follower];
    parsed.push_back(p);
  }
  std::map<std::string, bool> tie;
  for (const FreeParameter& p : full.parameters()) {
    const auto& widths = width_by_follower[p.name];
    bool ok =
        static_cast<int>(p.followers.size()) == N && N > 1 && static_cast<int>(widths.size()) == N;
    for (const auto& [f, w] : widths) ok = ok && w == widths.begin()->second;
    tie[p.name] = ok;
  }
  std::map<std::string, std::size_t> slot;
  for (std::size_t k = 0; k < parsed.size(); ++k) {
    const std::string key =
        tie[parsed[k].parameter] ? parsed[k].parameter + parsed[k].index : full.names()[k];
    auto [it, fresh] = slot.emplace(key, source.size());
    if (fresh) {
      source.emplace_back();
      lower.push_back(full.lower()[k]);
      upper.push_back(full.upper()[k]);
    }
    source[it->second].push_back(k);
  }
  return TiedMap(full.dimension(), std::move(source), std::move(lower), std::move(upper));
}

}  // namespace petune::tuning::internal
