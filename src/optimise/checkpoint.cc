// Checkpoint text format (version 2), one record per line, doubles as exact
// hexadecimal floats so that a resumed run continues bit for bit:
//   railstab-optimisation-checkpoint 2
//   generation G evaluations E elapsed S
//   rng <std::mt19937 state, 625 numbers>
//   population N        then N lines: x0 .. x5 f0 f1 feasible verified poles
//                       violation margin_roots stroke coil damping damping_hz radius
//   history H           then H lines: generation evaluations hv y_s phi_s elapsed
// Version 1 (before constraints) is still read: population lines
// kp ki kd f0 f1 feasible verified poles; an infeasible member's objectives
// are then re-derived from its poles by the optimiser.
// Parse() reads tokens separated by white space and rejects anything else:
// integers out of their type's range, numbers with trailing characters,
// counts N and H that the rest of the text cannot hold (each record needs
// at least two bytes per token), and text after the last record.
#include <charconv>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <system_error>
#include <type_traits>

#include <fmt/format.h>

#include "core/errors.h"
#include "optimise/pid_optimisation.h"

namespace railstab {

namespace {

constexpr std::string_view kMagic = "railstab-optimisation-checkpoint";

double ReadDouble(std::istream& in) {
  std::string token;
  in >> token;
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  if (token.empty() || end != token.c_str() + token.size()) {
    throw InvalidArgument(fmt::format("checkpoint: expected a number, got \"{}\"", token));
  }
  return v;
}

void Expect(std::istream& in, std::string_view word) {
  std::string token;
  in >> token;
  if (token != word) {
    throw InvalidArgument(fmt::format("checkpoint: expected \"{}\", got \"{}\"", word, token));
  }
}

template <class T>
T ReadInt(std::istream& in) {
  static_assert(std::is_integral_v<T>);
  std::string token;
  in >> token;
  T v = 0;
  const char* const last = token.data() + token.size();
  const auto [end, ec] = std::from_chars(token.data(), last, v);
  if (token.empty() || ec != std::errc() || end != last) {
    throw InvalidArgument(fmt::format("checkpoint: expected an integer in [{}, {}], got \"{}\"",
                                      std::numeric_limits<T>::min(),
                                      std::numeric_limits<T>::max(), token));
  }
  return v;
}

// A count of records of `tokens` tokens each, bounded by what the rest of
// the text can hold, so that a short text cannot make a huge allocation.
std::size_t ReadCount(std::istream& in, std::string_view what, std::size_t tokens,
                      std::size_t text_size) {
  const auto n = ReadInt<std::size_t>(in);
  const auto pos = in.tellg();
  const std::size_t remaining =
      pos < 0 ? 0 : text_size - std::min(text_size, static_cast<std::size_t>(pos));
  if (n > remaining / (2 * tokens)) {
    throw InvalidArgument(fmt::format(
        "checkpoint: {} {} needs at least {} bytes of records, only {} remain", what, n,
        n > std::numeric_limits<std::size_t>::max() / (2 * tokens) ? std::string("many")
                                                                   : std::to_string(n * 2 * tokens),
        remaining));
  }
  return n;
}

}  // namespace

std::string Checkpoint::Serialise() const {
  std::string out = fmt::format("{} 2\ngeneration {} evaluations {} elapsed {:a}\nrng {}\n",
                                kMagic, generation, evaluations, elapsed_s, rng_state);
  out += fmt::format("population {}\n", population.size());
  for (const Individual& i : population) {
    out += fmt::format("{:a} {:a} {:a} {:a} {:a} {:a} {:a} {:a} {} {} {} {:a} {} {:a} {:a} {:a} "
                       "{:a} {:a}\n",
                       i.x[0], i.x[1], i.x[2], i.x[3], i.x[4], i.x[5], i.f[0], i.f[1],
                       i.feasible ? 1 : 0, i.verified ? 1 : 0, i.unstable_poles, i.violation,
                       i.margin_roots, i.max_stroke, i.max_coil_force, i.least_damping_ratio,
                       i.least_damping_hz, i.spectral_radius);
  }
  out += fmt::format("history {}\n", history.size());
  for (const GenerationRow& r : history) {
    out += fmt::format("{} {} {:a} {:a} {:a} {:a}\n", r.generation, r.evaluations,
                       r.hypervolume, r.best_y_s, r.best_phi_s, r.elapsed_s);
  }
  return out;
}

Checkpoint Checkpoint::Parse(const std::string& text) {
  std::istringstream in(text);
  Checkpoint c;
  Expect(in, kMagic);
  std::string version;
  in >> version;
  if (version != "1" && version != "2") {
    throw InvalidArgument(fmt::format("checkpoint: version 1 or 2 expected, got \"{}\"", version));
  }
  const bool v1 = version == "1";
  c.version = v1 ? 1 : 2;
  Expect(in, "generation");
  c.generation = ReadInt<int>(in);
  Expect(in, "evaluations");
  c.evaluations = ReadInt<std::uint64_t>(in);
  Expect(in, "elapsed");
  c.elapsed_s = ReadDouble(in);
  Expect(in, "rng");
  std::string line;
  std::getline(in, line);
  c.rng_state = line.empty() ? line : line.substr(1);
  Expect(in, "population");
  c.population.resize(ReadCount(in, "population", v1 ? 8 : 18, text.size()));
  for (Individual& i : c.population) {
    for (int j = 0; j < (v1 ? 3 : kMaxVariables); ++j) i.x[j] = ReadDouble(in);
    for (double& f : i.f) f = ReadDouble(in);
    i.feasible = ReadInt<int>(in) != 0;
    i.verified = ReadInt<int>(in) != 0;
    i.unstable_poles = ReadInt<int>(in);
    if (v1) continue;
    i.violation = ReadDouble(in);
    i.margin_roots = ReadInt<int>(in);
    i.max_stroke = ReadDouble(in);
    i.max_coil_force = ReadDouble(in);
    i.least_damping_ratio = ReadDouble(in);
    i.least_damping_hz = ReadDouble(in);
    i.spectral_radius = ReadDouble(in);
  }
  Expect(in, "history");
  c.history.resize(ReadCount(in, "history", 6, text.size()));
  for (GenerationRow& r : c.history) {
    r.generation = ReadInt<int>(in);
    r.evaluations = ReadInt<std::uint64_t>(in);
    r.hypervolume = ReadDouble(in);
    r.best_y_s = ReadDouble(in);
    r.best_phi_s = ReadDouble(in);
    r.elapsed_s = ReadDouble(in);
  }
  std::string rest;
  if (in >> rest) {
    throw InvalidArgument(fmt::format("checkpoint: unexpected \"{}\" after the history", rest));
  }
  return c;
}

}  // namespace railstab
