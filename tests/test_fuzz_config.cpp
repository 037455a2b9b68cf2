// Fuzzing of the training config parser (parse_train_config_text in rl/train_config.h), seeded
// and bounded: the full default config text with lines replaced by known or random keys and
// values at the edges (NaN, infinities, overflowing integers, range bounds, odd spellings),
// overlong lines, NUL bytes, missing or repeated '=', comments, CR line ends, and byte-level
// edits. Each must fail with a message naming the source and line, or give a config whose own
// text reads back to the same text (so every value it holds passed the option's checks).
#include "core/rng.h"
#include "rl/train_config.h"
#include "tests/check.h"
#include "tests/fuzz_mutate.h"

#include <cstdio>
#include <string>
#include <vector>

namespace {

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

std::vector<std::string> split_lines(const std::string& text) {
    std::vector<std::string> lines;
    size_t start = 0;
    while (start < text.size()) {
        size_t end = text.find('\n', start);
        if (end == std::string::npos) end = text.size();
        lines.push_back(text.substr(start, end - start));
        start = end + 1;
    }
    return lines;
}

std::string join_lines(const std::vector<std::string>& lines) {
    std::string text;
    for (const std::string& l : lines) text += l + "\n";
    return text;
}

// the keys of the default config text, in order
std::vector<std::string> known_keys(const std::vector<std::string>& lines) {
    std::vector<std::string> keys;
    for (const std::string& l : lines) keys.push_back(l.substr(0, l.find(" = ")));
    return keys;
}

const char* const kEdgeValues[] = {
    "", "nan", "NaN", "-nan", "inf", "-inf", "infinity", "1e308", "1e309", "-1e309", "4.9e-324",
    "2.5e-324", "0x10", "0", "-0", "1", "-1", "1e-8", "9.9e-9", "1.0000001", "100", "100.5",
    "4096", "4097", "65536", "65537", "1073741824", "1073741825", "2147483647", "2147483648",
    "-2147483649", "9223372036854775807", "9223372036854775808", "-9223372036854775808",
    "-9223372036854775809", "18446744073709551615", "18446744073709551616", "1099511627776",
    "1099511627777", "1.", ".5", "+1", "1 2", "1e", "e5", "--", "true", "false", "yes", "on",
    "2", "0.5", "1e3", "dense", "sparse", "default", "PointMaze", "AntMaze", "hiro", "hidi",
    "hidi-eps", "runs/x", "/dev/null", "=", "==", "a=b", "\t", "\xff\xfe", "\xc3\xa9"};

// one line-level edit of the config lines
void mutate_lines(std::vector<std::string>* lines, const std::vector<std::string>& keys, Rng* rng) {
    const size_t n_edge = sizeof kEdgeValues / sizeof kEdgeValues[0];
    const auto random_text = [&](size_t max_len) {
        std::string s(size_t(rng->below(max_len + 1)), ' ');
        for (char& c : s) c = char(rng->below(256));
        return s;
    };
    const size_t at = size_t(rng->below(lines->size() + 1));
    std::string line;
    switch (rng->below(9)) {
        case 0:   // a known key with an edge value
        case 1:
            line = keys[size_t(rng->below(keys.size()))] + " = " + kEdgeValues[rng->below(n_edge)];
            break;
        case 2:   // a known key, dashed or not, with a random value
            line = std::string(rng->below(2) ? "--" : "") + keys[size_t(rng->below(keys.size()))] +
                   "=" + random_text(12);
            break;
        case 3:   // a random key
            line = random_text(20) + " = " + kEdgeValues[rng->below(n_edge)];
            break;
        case 4:   // no '='
            line = keys[size_t(rng->below(keys.size()))] + " " + kEdgeValues[rng->below(n_edge)];
            break;
        case 5:   // an overlong line: key or value of up to 200k characters
            line = rng->below(2) ? std::string(size_t(1 + rng->below(200000)), 'k') + " = 1"
                                 : keys[size_t(rng->below(keys.size()))] + " = " +
                                       std::string(size_t(1 + rng->below(200000)), '7');
            break;
        case 6: {   // a NUL byte inside a known line
            if (lines->empty()) return;
            std::string& l = (*lines)[at % lines->size()];
            l.insert(size_t(rng->below(l.size() + 1)), 1, '\0');
            return;
        }
        case 7: {   // a comment, CR line end or blank padding on a known line
            if (lines->empty()) return;
            std::string& l = (*lines)[at % lines->size()];
            const uint64_t how = rng->below(3);
            l = how == 0 ? l + " # note" : how == 1 ? l + "\r" : " \t " + l + " \t";
            return;
        }
        default:   // a line removed
            if (!lines->empty()) lines->erase(lines->begin() + long(at % lines->size()));
            return;
    }
    if (rng->below(2) && at < lines->size()) (*lines)[at] = line;
    else lines->insert(lines->begin() + long(at), line);
}

struct Outcome {
    int valid = 0;
    int rejected = 0;
};

// parses text and checks the outcome: a message naming the source and a line, or a config
// whose text reads back to itself
bool parse_checked(const std::string& text, Outcome* outcome, std::string* message) {
    TrainConfig config;
    std::string error;
    const bool ok = parse_train_config_text(text, "fuzz.conf", config, &error);
    if (ok) {
        const std::string written = train_config_text(config);
        TrainConfig again;
        std::string again_error;
        if (!parse_train_config_text(written, "written", again, &again_error)) {
            std::fprintf(stderr, "a parsed config does not read back: %s\n", again_error.c_str());
            CHECK(false);
        }
        CHECK(train_config_text(again) == written);
        ++outcome->valid;
    } else {
        CHECK(error.compare(0, 10, "fuzz.conf:") == 0);
        CHECK(error.size() > 12);
        ++outcome->rejected;
    }
    if (message) *message = error;
    return ok;
}

}  // namespace

int main() {
    const std::string defaults = train_config_text(TrainConfig());
    const std::vector<std::string> lines = split_lines(defaults);
    const std::vector<std::string> keys = known_keys(lines);
    CHECK(keys.size() > 40);
    Outcome total;
    CHECK(parse_checked(defaults, &total, nullptr));

    // targeted edge values: non-finite and overflowing numbers are rejected on the line they are
    {
        const char* const rejected[] = {
            "steps = nan", "steps = inf", "steps = 1e3", "steps = 9223372036854775808",
            "steps = -9223372036854775809", "steps = 0", "seed = -1",
            "seed = 18446744073709551616", "low-actor-lr = nan", "low-actor-lr = inf",
            "low-actor-lr = -inf", "high-gamma = 1e309", "high-gamma = 1.0000001",
            "low-hidden = 4097", "low-buffer = 1073741825", "threads = 0", "psi = 1e309",
            "epsilon = NaN", "gp-ard = 2", "method = HIDI", "env = NoSuchTask",
            "stochastic = inf", "low-batch", "= 5", "low-batch = 1 2", "low-batch = 0x10",
            "matmul-precision = medium", "matmul-precision = HIGH"};
        for (const char* line : rejected) {
            std::string error;
            CHECK(!parse_checked(join_lines(lines) + line + "\n", &total, &error));
            CHECK(contains(error, "fuzz.conf:" + std::to_string(lines.size() + 1) + ": "));
        }
        const char* const accepted[] = {"steps = 1099511627776", "seed = 18446744073709551615",
                                        "low-actor-lr = 1e-8", "high-gamma = 0", "low-hidden = 4096",
                                        "--threads = 256", "  psi=1e6  # top", "gp-ard = 1\r",
                                        "matmul-precision = high"};
        for (const char* line : accepted) CHECK(parse_checked(join_lines(lines) + line + "\n", &total, nullptr));
    }

    // random line-level edits of the default text, one to four per case
    Rng rng(77);
    Outcome line_edits;
    for (int i = 0; i < 5000; ++i) {
        std::vector<std::string> edited = lines;
        for (uint64_t k = 1 + rng.below(4); k > 0; --k) mutate_lines(&edited, keys, &rng);
        parse_checked(join_lines(edited), &line_edits, nullptr);
    }
    CHECK(line_edits.valid > 0 && line_edits.rejected > 0);

    // byte-level edits of short configs (a few lines of the default text)
    Outcome byte_edits;
    for (int i = 0; i < 5000; ++i) {
        const size_t first = size_t(rng.below(lines.size()));
        std::vector<std::string> few(lines.begin() + long(first),
                                     lines.begin() + long(std::min(lines.size(), first + 4)));
        const std::string text = join_lines(few);
        std::vector<uint8_t> bytes(text.begin(), text.end());
        for (uint64_t k = 1 + rng.below(3); k > 0; --k) bytes = fuzz::mutate_bytes(bytes, &rng);
        parse_checked(std::string(bytes.begin(), bytes.end()), &byte_edits, nullptr);
    }
    CHECK(byte_edits.valid > 0 && byte_edits.rejected > 0);

    // an empty text and a text of only comments and blanks are the defaults
    CHECK(parse_checked("", &total, nullptr));
    CHECK(parse_checked("# nothing\n\n   \n\t# more\n", &total, nullptr));

    std::printf("config fuzz: %d line-edited (%d valid), %d byte-edited (%d valid), %d targeted\n",
                line_edits.valid + line_edits.rejected, line_edits.valid,
                byte_edits.valid + byte_edits.rejected, byte_edits.valid, total.valid + total.rejected);
    return 0;
}
