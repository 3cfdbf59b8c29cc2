#pragma once

// Deterministic PDFs (internal to semexp_plot).

#include <string>

namespace semexp::plot {

// Cairo 1.16 (Debian 12) stamps /CreationDate (and newer ones /ModDate) with the current time and
// ignores SOURCE_DATE_EPOCH. Replaces every such value in the Info dictionary by 1970-01-01
// 00:00:00 of the same length, so the xref table's byte offsets stay valid. Returns how many
// values were replaced.
int FixPdfDates(std::string& pdf);

}  // namespace semexp::plot
