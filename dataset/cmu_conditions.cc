#include "dataset/cmu_conditions.h"

#include <ctime>
#include <stdexcept>

#include "core/input_error.h"
#include "dataset/cmu_dataset.h"

namespace proca {

std::string FoliageName(Foliage f) {
  switch (f) {
    case Foliage::kFoliage:
      return "Foliage";
    case Foliage::kMixed:
      return "Mixed Foliage";
    case Foliage::kNone:
      return "No Foliage";
  }
  return "?";
}

std::string Condition::Label() const {
  return weather + " + " + FoliageName(foliage) + (snow ? " + Snow" : "");
}

const std::vector<Condition>& AllConditions() {
  static const std::vector<Condition> kConditions = {
      {'A', "2011-04-04", "Sunny", Foliage::kNone, false},
      {'B', "2010-09-01", "Sunny", Foliage::kFoliage, false},
      {'C', "2010-09-15", "Sunny", Foliage::kFoliage, false},
      {'D', "2010-10-01", "Cloudy", Foliage::kFoliage, false},
      {'E', "2010-10-19", "Sunny", Foliage::kFoliage, false},
      {'F', "2010-10-28", "Overcast", Foliage::kMixed, false},
      {'G', "2010-11-03", "Low Sun", Foliage::kMixed, false},
      {'H', "2010-11-12", "Low Sun", Foliage::kMixed, false},
      {'I', "2010-11-22", "Cloudy", Foliage::kMixed, false},
      {'J', "2010-12-21", "Low Sun", Foliage::kNone, true},
      {'K', "2011-03-04", "Low Sun", Foliage::kFoliage, false},
      {'L', "2011-07-28", "Overcast", Foliage::kFoliage, false},
  };
  return kConditions;
}

const Condition& ConditionByDate(const std::string& date) {
  for (const Condition& c : AllConditions()) {
    if (c.date == date) return c;
  }
  throw std::out_of_range("no CMU-Seasons condition on " + date);
}

std::optional<Condition> ConditionOfImage(std::string_view name) {
  CmuImageName parsed;
  try {
    parsed = ParseCmuImageName(name);
  } catch (const InputError&) {
    return std::nullopt;
  }
  // Drives ran in daylight; Pittsburgh standard time keeps every one on its date.
  const std::time_t t = static_cast<std::time_t>(parsed.timestamp_us / 1000000 - 5 * 3600);
  std::tm tm{};
  if (gmtime_r(&t, &tm) == nullptr) return std::nullopt;
  char date[16];
  std::strftime(date, sizeof date, "%Y-%m-%d", &tm);
  for (const Condition& c : AllConditions()) {
    if (c.date == date) return c;
  }
  return std::nullopt;
}

}  // namespace proca
