// A small stand-in for libFuzzer's driver, for compilers without -fsanitize=fuzzer (GCC):
// replays every input of the given files and folders, then mutates them at random (bit
// flips, byte edits, deletions, duplications, dictionary tokens, splices) for a bounded time.
// It takes the libFuzzer flags CI uses: -max_total_time=S -runs=N -seed=N -dict=FILE; other
// -flags are ignored. Coverage-blind, so weaker than libFuzzer; under ASan+UBSan it still
// finds crashes and broken invariants. Exit 0 when nothing failed (a failure aborts).

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;
using Bytes = std::string;

constexpr std::size_t kMaxInputBytes = std::size_t{1} << 20 | 4096;

void run_one(const Bytes& input) {
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
}

Bytes read_file(const fs::path& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) return {};
  Bytes bytes(static_cast<std::size_t>(size), '\0');
  std::ifstream in(path, std::ios::binary);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  return bytes;
}

// libFuzzer dictionary lines: name="value" or "value", with \\, \" and \xNN escapes.
std::vector<Bytes> read_dictionary(const fs::path& path) {
  std::vector<Bytes> tokens;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto open = line.find('"');
    const auto close = line.rfind('"');
    if (line.empty() || line[0] == '#' || open == std::string::npos || close <= open) continue;
    Bytes token;
    for (std::size_t i = open + 1; i < close; ++i) {
      if (line[i] == '\\' && i + 1 < close) {
        if (line[i + 1] == 'x' && i + 3 < close) {
          token += static_cast<char>(std::stoi(line.substr(i + 2, 2), nullptr, 16));
          i += 3;
        } else {
          token += line[++i];
        }
      } else {
        token += line[i];
      }
    }
    tokens.push_back(token);
  }
  return tokens;
}

class Mutator {
 public:
  Mutator(std::uint64_t seed, std::vector<Bytes> dictionary)
      : rng_(seed), dictionary_(std::move(dictionary)) {}

  Bytes mutate(const std::vector<Bytes>& corpus) {
    Bytes input = corpus[below(corpus.size())];
    const std::size_t edits = 1 + below(4);
    for (std::size_t i = 0; i < edits; ++i) edit(input, corpus);
    if (input.size() > kMaxInputBytes) input.resize(kMaxInputBytes);
    return input;
  }

 private:
  std::size_t below(std::size_t n) {
    return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_);
  }
  char byte() { return static_cast<char>(below(256)); }

  void edit(Bytes& s, const std::vector<Bytes>& corpus) {
    switch (below(9)) {
      case 0:
        if (!s.empty()) s[below(s.size())] ^= static_cast<char>(1u << below(8));
        break;
      case 1:
        if (!s.empty()) s[below(s.size())] = byte();
        break;
      case 2:
        s.insert(s.begin() + static_cast<std::ptrdiff_t>(below(s.size() + 1)), byte());
        break;
      case 3:
        if (!s.empty()) {
          const std::size_t at = below(s.size());
          s.erase(at, 1 + below(std::min<std::size_t>(16, s.size() - at)));
        }
        break;
      case 4:
        if (!s.empty()) {  // duplicate a slice: grows nesting and lengths
          const std::size_t at = below(s.size());
          const Bytes slice = s.substr(at, 1 + below(32));
          s.insert(below(s.size() + 1), slice);
        }
        break;
      case 5:
        if (!dictionary_.empty())
          s.insert(below(s.size() + 1), dictionary_[below(dictionary_.size())]);
        break;
      case 6: {  // splice with another input
        const Bytes& other = corpus[below(corpus.size())];
        s = s.substr(0, below(s.size() + 1)) + other.substr(below(other.size() + 1));
        break;
      }
      case 7: {  // a run of one character (long strings, deep nesting)
        const char c = "[{\"9 \\"[below(6)];
        s.insert(below(s.size() + 1), Bytes(1 + below(below(64) == 0 ? 70000 : 64), c));
        break;
      }
      default:  // an interesting number
        static constexpr const char* kNumbers[] = {"0",
                                                   "-1",
                                                   "1e308",
                                                   "1e-320",
                                                   "-0.0",
                                                   "4294967296",
                                                   "9007199254740993",
                                                   "1e400",
                                                   "18446744073709551615",
                                                   "0.5"};
        s.insert(below(s.size() + 1), kNumbers[below(std::size(kNumbers))]);
        break;
    }
  }

  std::mt19937_64 rng_;
  std::vector<Bytes> dictionary_;
};

}  // namespace

int main(int argc, char** argv) {
  double max_total_time_s = 10.0;
  long long max_runs = -1;
  std::uint64_t seed = 1;
  std::vector<Bytes> dictionary;
  std::vector<Bytes> corpus;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    const auto value = [&](std::string_view flag) { return std::string(arg.substr(flag.size())); };
    if (arg.rfind("-max_total_time=", 0) == 0) {
      max_total_time_s = std::stod(value("-max_total_time="));
    } else if (arg.rfind("-runs=", 0) == 0) {
      max_runs = std::stoll(value("-runs="));
    } else if (arg.rfind("-seed=", 0) == 0) {
      seed = std::stoull(value("-seed="));
    } else if (arg.rfind("-dict=", 0) == 0) {
      dictionary = read_dictionary(value("-dict="));
    } else if (!arg.empty() && arg[0] == '-') {
      continue;  // a libFuzzer flag this driver does not have
    } else if (fs::is_directory(arg)) {
      for (const auto& entry : fs::directory_iterator(arg)) {
        if (entry.is_regular_file()) corpus.push_back(read_file(entry.path()));
      }
    } else if (fs::is_regular_file(arg)) {
      corpus.push_back(read_file(arg));
    }
  }
  for (const auto& input : corpus) run_one(input);
  std::printf("replayed %zu inputs\n", corpus.size());
  if (corpus.empty()) corpus.push_back("{}");

  Mutator mutator(seed, std::move(dictionary));
  const auto start = std::chrono::steady_clock::now();
  const auto deadline = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                    std::chrono::duration<double>(max_total_time_s));
  long long runs = 0;
  while ((max_runs < 0 || runs < max_runs) && std::chrono::steady_clock::now() < deadline) {
    run_one(mutator.mutate(corpus));
    ++runs;
  }
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("done: %lld mutated inputs in %.1f s (seed %llu), no failure\n", runs, elapsed,
              static_cast<unsigned long long>(seed));
  return 0;
}
