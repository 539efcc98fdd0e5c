// Checkpoint text format (version 1), one record per line, doubles as exact
// hexadecimal floats so that a resumed run continues bit for bit:
//   railstab-optimisation-checkpoint 1
//   generation G evaluations E elapsed S
//   rng <std::mt19937 state, 625 numbers>
//   population N        then N lines: kp ki kd f0 f1 feasible verified poles
//   history H           then H lines: generation evaluations hv y_s phi_s elapsed
#include <cstdlib>
#include <sstream>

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
  long long v = 0;
  if (!(in >> v)) throw InvalidArgument("checkpoint: expected an integer");
  return static_cast<T>(v);
}

}  // namespace

std::string Checkpoint::Serialise() const {
  std::string out = fmt::format("{} 1\ngeneration {} evaluations {} elapsed {:a}\nrng {}\n",
                                kMagic, generation, evaluations, elapsed_s, rng_state);
  out += fmt::format("population {}\n", population.size());
  for (const Individual& i : population) {
    out += fmt::format("{:a} {:a} {:a} {:a} {:a} {} {} {}\n", i.x[0], i.x[1], i.x[2], i.f[0],
                       i.f[1], i.feasible ? 1 : 0, i.verified ? 1 : 0, i.unstable_poles);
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
  Expect(in, "1");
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
  const auto n = ReadInt<std::size_t>(in);
  if (n > 10'000'000) throw InvalidArgument("checkpoint: population too large");
  c.population.resize(n);
  for (Individual& i : c.population) {
    for (double& x : i.x) x = ReadDouble(in);
    for (double& f : i.f) f = ReadDouble(in);
    i.feasible = ReadInt<int>(in) != 0;
    i.verified = ReadInt<int>(in) != 0;
    i.unstable_poles = ReadInt<int>(in);
  }
  Expect(in, "history");
  const auto h = ReadInt<std::size_t>(in);
  if (h > 10'000'000) throw InvalidArgument("checkpoint: history too long");
  c.history.resize(h);
  for (GenerationRow& r : c.history) {
    r.generation = ReadInt<int>(in);
    r.evaluations = ReadInt<std::uint64_t>(in);
    r.hypervolume = ReadDouble(in);
    r.best_y_s = ReadDouble(in);
    r.best_phi_s = ReadDouble(in);
    r.elapsed_s = ReadDouble(in);
  }
  return c;
}

}  // namespace railstab
