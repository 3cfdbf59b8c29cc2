#include "pipeline/plot/pdf.h"

#include <string_view>

namespace semexp::plot {
namespace {

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// "D:YYYYMMDDHHmmSS" then an optional zone such as "Z" or "+01'00'": the first fourteen digits
// become the epoch, later digits (the zone offset) 0; everything else keeps its place.
void FixDate(std::string& pdf, size_t begin, size_t end) {
  static constexpr std::string_view kEpoch = "19700101000000";
  size_t digit = 0;
  for (size_t i = begin; i < end; ++i) {
    if (!IsDigit(pdf[i])) continue;
    pdf[i] = digit < kEpoch.size() ? kEpoch[digit] : '0';
    ++digit;
  }
}

}  // namespace

int FixPdfDates(std::string& pdf) {
  int fixed = 0;
  for (std::string_view key : {"/CreationDate (", "/ModDate ("}) {
    for (size_t at = pdf.find(key); at != std::string::npos; at = pdf.find(key, at + 1)) {
      const size_t begin = at + key.size();
      const size_t end = pdf.find(')', begin);
      if (end == std::string::npos) break;
      FixDate(pdf, begin, end);
      ++fixed;
    }
  }
  return fixed;
}

}  // namespace semexp::plot
