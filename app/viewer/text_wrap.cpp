#include "viewer/text_wrap.h"

#include <algorithm>

namespace hwm::app {

namespace {

// Breaks one paragraph (no '\n') into lines; leading spaces indent every line of the paragraph. Each word is
// measured once and a line's width is the sum of its pieces (exact for fonts without kerning, as ImGui's;
// where a measure rounds up, a line only breaks a word earlier), so a paragraph costs linear time: the
// viewer wraps every message of its log every frame.
void wrap_paragraph(std::string_view p, float max_width, const std::function<float(std::string_view)>& width_of,
                    std::vector<std::string>& out) {
  const size_t lead = std::min(p.find_first_not_of(' '), p.size());
  const std::string indent(p.substr(0, lead));
  p.remove_prefix(lead);
  max_width = std::max(max_width - width_of(indent), width_of("M"));
  const float space_w = width_of(" ");
  std::string line;
  float line_w = 0;
  size_t i = 0;
  auto flush = [&] {
    out.push_back(indent + line);
    line.clear();
    line_w = 0;
  };
  while (i < p.size()) {
    const size_t space = p.find(' ', i);
    const std::string_view word = p.substr(i, space == std::string_view::npos ? std::string_view::npos : space - i);
    i = space == std::string_view::npos ? p.size() : space + 1;
    const float word_w = width_of(word);
    const float joined_w = line.empty() ? word_w : line_w + space_w + word_w;
    if (joined_w <= max_width || (line.empty() && word.empty())) {
      if (!line.empty()) line += ' ';
      line += word;
      line_w = joined_w;
      continue;
    }
    if (!line.empty()) flush();
    if (word_w <= max_width) {
      line = std::string(word);
      line_w = word_w;
      continue;
    }
    // A token wider than the line: as many characters per line as fit (at least one).
    size_t k = 0;
    while (k < word.size()) {
      size_t n = 1;
      while (k + n < word.size() && width_of(word.substr(k, n + 1)) <= max_width) ++n;
      line = std::string(word.substr(k, n));
      line_w = width_of(line);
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
