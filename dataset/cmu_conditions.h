// The twelve CMU-Seasons conditions (docs/cmu-seasons.md): the reference traversal
// and the eleven query dates, with the weather, foliage and snow that the
// paper's tables group by. The synthetic benchmark renders the same twelve.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace proca {

enum class Foliage { kFoliage, kMixed, kNone };
std::string FoliageName(Foliage f);  // "Foliage", "Mixed Foliage", "No Foliage"

struct Condition {
  char domain;               // PROCA training domain letter, 'A'..'L'
  std::string date;          // YYYY-MM-DD, as in CMU-Seasons
  std::string weather;       // "Sunny", "Cloudy", "Overcast", "Low Sun"
  Foliage foliage;
  bool snow;
  std::string Label() const; // e.g. "Low Sun + No Foliage + Snow"
  bool IsReference() const { return domain == 'A'; }
  // The column of the paper's Table I: the snowy traversal is "Snow",
  // every other one its weather.
  std::string WeatherColumn() const { return snow ? "Snow" : weather; }
};

// Reference first ('A', 2011-04-04, Sunny + No Foliage), then the eleven
// query conditions in date order ('B'..'L').
const std::vector<Condition>& AllConditions();
// Throws std::out_of_range for a date that is not a CMU-Seasons traversal.
const Condition& ConditionByDate(const std::string& date);
// The condition of an image named img_<index>_c<k>_<timestamp>us.jpg, from
// the date of its timestamp in Pittsburgh (UTC-5); nullopt for other names
// or dates.
std::optional<Condition> ConditionOfImage(std::string_view name);

}  // namespace proca
