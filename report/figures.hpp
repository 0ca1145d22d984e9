// The page's figures: gnuplot data (.dat), script (.gp), PNG and PDF of every figure the layout
// declares (ReportLayout::figures, from the grid's [[figure]] sections), in declaration order.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "report/claims.hpp"
#include "report/curves.hpp"
#include "report/results_table.hpp"

namespace dspbench::report {

// A figure drawn: its file stem, the page's title for it and its caption.
struct DrawnFigure {
  std::string name, title, caption;
};

struct FigureInputs {
  const std::vector<ResultRecord>& results;
  const FilterLogs& logs;
  const std::vector<CurveSeries>& curves;
  const ReportLayout& layout;
  std::string dir;      // where the files go (DIR/report/figures)
  std::string gnuplot;  // the program (found: the caller checks)
  uint64_t seed = 0;    // root of the bootstrap streams
  int reps = 50000;
};

struct DrawnFigures {
  std::vector<DrawnFigure> figures;
  std::vector<std::string> gaps;  // "name: why it was not drawn" (no runs)
};

// Draws layout.figures in order; the files written are appended to `files`, gnuplot's failures to `notes`.
DrawnFigures draw_figures(const FigureInputs& in, std::vector<std::string>& files, std::vector<std::string>& notes);

// The gnuplot run draw_figures uses, for figures drawn elsewhere on the page: writes DIR/NAME.dat
// (`data`) and DIR/NAME.gp (NAME chosen by the caller's code, never taken from data) and runs
// gnuplot in a scratch directory for NAME.png and NAME.pdf, renamed into DIR; false (and a note)
// when gnuplot fails. `body` plots NAME.dat.
bool draw_gnuplot_figure(const std::string& gnuplot, const std::string& dir, const std::string& name, const std::string& data,
                         const std::string& body, std::vector<std::string>& files, std::vector<std::string>& notes);
// `s` as the text of a single-quoted gnuplot string (without the quotes): every string from data
// in a script goes through it.
std::string gnuplot_text(const std::string& s);

}  // namespace dspbench::report
