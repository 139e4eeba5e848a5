// "did you mean ...?" for misspelled names, fields and types.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace itasc {

// Optimal-string-alignment distance (Levenshtein with adjacent transpositions).
std::size_t edit_distance(std::string_view a, std::string_view b);

// The candidate closest to `word`, if close enough to be a likely typo
// (distance <= max(1, |word| / 3), ties broken by the order of the candidates).
std::optional<std::string> closest_match(std::string_view word,
                                         std::span<const std::string> candidates);

// "did you mean 'x'?" or "" when nothing is close.
std::string did_you_mean(std::string_view word, std::span<const std::string> candidates);

}  // namespace itasc
