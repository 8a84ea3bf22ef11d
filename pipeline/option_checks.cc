#include "pipeline/option_checks.h"

#include <charconv>
#include <cmath>
#include <functional>
#include <string>

#include "core/input_error.h"
#include "core/text_io.h"
#include "pipeline/query_shard.h"

namespace proca {
namespace {

// The option's text as a number; NaN when it is not one.
double Number(const std::string& text) {
  double v = std::nan("");
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nan("");
  return v;
}

CLI::Validator Check(std::function<bool(double)> ok, const std::string& rule) {
  return CLI::Validator(
      [ok, rule](std::string& text) -> std::string {
        const double v = Number(text);
        if (!std::isfinite(v)) return "must be a number, got '" + text + "'";
        return ok(v) ? std::string() : "must be " + rule + ", got " + text;
      },
      rule);
}

}  // namespace

CLI::Validator UnsignedInteger() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        unsigned long long v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec != std::errc() || end != text.data() + text.size()) {
          return "must be a whole number from 0 to 18446744073709551615, got '" + text + "'";
        }
        return std::string();
      },
      "UINT");
}

CLI::Validator AtLeast(double min) {
  return Check([min](double v) { return v >= min; }, "at least " + FormatDouble(min));
}

CLI::Validator Above(double min) {
  return Check([min](double v) { return v > min; }, "greater than " + FormatDouble(min));
}

CLI::Validator AllOrAtLeast(double min) {
  return Check([min](double v) { return v == -1 || v >= min; }, "-1 (all) or at least " + FormatDouble(min));
}

CLI::Validator Within(double lo, double hi) {
  return Check([lo, hi](double v) { return v >= lo && v <= hi; },
               "from " + FormatDouble(lo) + " to " + FormatDouble(hi));
}

CLI::Validator ShardSpec() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          ParseQueryShard(text);
          return {};
        } catch (const InputError&) {
          return "must be I/N with 0 <= I < N (the I-th of N parts, counted from 0), got " + text;
        }
      },
      "I/N");
}

}  // namespace proca
