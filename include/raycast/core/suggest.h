#pragma once
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

namespace raycast {

// "Did you mean" for a misspelt keyword or option: the candidate nearest to
// `word` by optimal string alignment distance (Levenshtein's edits plus the
// swap of two neighbours, the commonest typo), if it is near enough to be a
// likely intent: at most a third of the word's length, and at least 1, edits,
// or the one candidate that begins with the word (an abbreviation).
// Ties go to the candidate listed first. Empty when none qualifies.
std::string_view nearestWord(std::string_view word, const std::vector<std::string_view>& candidates);

// " (did you mean 'X'?)", or "" when nearestWord finds nothing.
std::string didYouMean(std::string_view word, const std::vector<std::string_view>& candidates);

}  // namespace raycast
