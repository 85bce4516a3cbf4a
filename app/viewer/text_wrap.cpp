#include "viewer/text_wrap.h"

#include <algorithm>

namespace hwm::app {

namespace {

// Breaks one paragraph (no '\n') into lines.
// Leading spaces indent every line of the paragraph.
void wrap_paragraph(std::string_view p, float max_width, const std::function<float(std::string_view)>& width_of,
                    std::vector<std::string>& out) {
  const size_t lead = std::min(p.find_first_not_of(' '), p.size());
  const std::string indent(p.substr(0, lead));
  p.remove_prefix(lead);
  max_width = std::max(max_width - width_of(indent), width_of("M"));
  std::string line;
  size_t i = 0;
  auto flush = [&] {
    out.push_back(indent + line);
    line.clear();
  };
  while (i < p.size()) {
    const size_t space = p.find(' ', i);
    const std::string_view word = p.substr(i, space == std::string_view::npos ? std::string_view::npos : space - i);
    i = space == std::string_view::npos ? p.size() : space + 1;
    const std::string candidate = line.empty() ? std::string(word) : line + " " + std::string(word);
    if (width_of(candidate) <= max_width || (line.empty() && word.empty())) {
      line = candidate;
      continue;
    }
    if (!line.empty()) flush();
    if (width_of(word) <= max_width) {
      line = std::string(word);
      continue;
    }
    // A token wider than the line: as many characters per line as fit (at least one).
    size_t k = 0;
    while (k < word.size()) {
      size_t n = 1;
      while (k + n < word.size() && width_of(word.substr(k, n + 1)) <= max_width) ++n;
      line = std::string(word.substr(k, n));
      k += n;
      if (k < word.size()) flush();
    }
  }
  flush();
}

}  // namespace

std::vector<std::string> wrap_words(std::string_view text, float max_width,
                                    const std::function<float(std::string_view)>& width_of) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t nl = text.find('\n', start);
    wrap_paragraph(text.substr(start, nl == std::string_view::npos ? std::string_view::npos : nl - start), max_width,
                   width_of, out);
    if (nl == std::string_view::npos) break;
    start = nl + 1;
  }
  return out;
}

}  // namespace hwm::app
