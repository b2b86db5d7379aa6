// Near-miss suggestions for names a user typed ("tigre" -> "tiger").
#pragma once

#include <string>
#include <vector>

namespace xmogen {

// Edit distance (insert, delete, substitute, swap adjacent), case-insensitive.
int editDistance(const std::string& a, const std::string& b);

// Up to `max_results` candidates closest to `query` whose distance is at most a third of the
// longer length (or which contain the query), closest first; ties keep the candidates' order.
std::vector<std::string> nearestStrings(const std::string& query,
                                        const std::vector<std::string>& candidates,
                                        size_t max_results);

}  // namespace xmogen
