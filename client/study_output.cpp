#include "study_output.h"

namespace pipeflow::client {

namespace {
Table study_table(const v1::Study& study) {
  Table table;
  for (const std::string& parameter : study.parameters()) table.columns.push_back({parameter});
  table.columns.insert(table.columns.end(), {{"runs"},
                                             {"succeeded"},
                                             {"Q", "Q [kg/s]", true},
                                             {"v_z", "<v_z> [m/s]", true},
                                             {"sigma_mdot0", "σ(ṁ0) [kg/s]", true},
                                             {"jammed_fraction", "jammed"},
                                             {"wall_time", "wall time [s]"}});
  for (const v1::StudyRow& row : study.rows()) {
    std::vector<Cell> cells;
    for (const std::string& parameter : study.parameters()) {
      Cell value;
      for (const v1::AxisValue& point_value : row.point_values())
        if (point_value.path() == parameter) value = point_value.value();
      cells.push_back(value);
    }
    cells.insert(cells.end(), {std::uint64_t{row.runs()}, std::uint64_t{row.succeeded()}});
    if (row.succeeded() == 0) {  // no statistics: leave them blank rather than print zeros
      cells.resize(table.columns.size());
    } else {
      auto estimate = [](const v1::Estimate& e) { return MeanWithError{e.mean(), e.standard_error()}; };
      cells.insert(cells.end(),
                   {estimate(row.mass_flux()), estimate(row.mean_axial_velocity()),
                    estimate(row.mass_flux_z0_sigma()), row.jammed_fraction(), row.wall_time().mean()});
    }
    table.rows.push_back(std::move(cells));
  }
  return table;
}

// One row per fitted parameter, then the fit's R², each beside the paper's value.
std::vector<std::vector<Cell>> fit_rows(const v1::FitResult& fit) {
  std::vector<std::vector<Cell>> rows;
  for (const v1::FittedParameter& p : fit.parameters())
    rows.push_back({p.name(), MeanWithError{p.value(), p.standard_error()}, p.has_paper() ? Cell(p.paper()) : Cell()});
  if (fit.has_r_squared())
    rows.push_back({"R^2 over " + std::to_string(fit.points()) + " rows", fit.r_squared(),
                    fit.has_paper_r_squared() ? Cell(fit.paper_r_squared()) : Cell()});
  return rows;
}

const std::vector<Column> kFitColumns = {{"parameter"}, {"value", "value", true}, {"paper"}};

// CSV: the fits in one table, the law in a column of each row; the notes go to stderr.
void print_fits_csv(std::ostream& out, std::ostream& err, const v1::Study& study) {
  Table table;
  table.columns = {{"law"}};
  table.columns.insert(table.columns.end(), kFitColumns.begin(), kFitColumns.end());
  for (const v1::FitResult& fit : study.fits()) {
    for (std::vector<Cell>& row : fit_rows(fit)) {
      row.insert(row.begin(), fit.law());
      table.rows.push_back(std::move(row));
    }
    for (const std::string& note : fit.notes()) err << study.sweep_id() << ": " << note << '\n';
  }
  print_table(out, table, OutputFormat::csv);
}

// A table per fit, under its law and its notes: the law is as wide as a line, not a column of each row.
void print_fits_for_people(std::ostream& out, const v1::Study& study) {
  const auto paragraph = [&out](const std::string& lead, const std::string& text) {
    const std::string indent(lead.size(), ' ');
    const std::vector<std::string> lines = wrapped(text, kTableWidth - lead.size());
    for (std::size_t i = 0; i < lines.size(); ++i) out << (i == 0 ? lead : indent) << lines[i] << '\n';
  };
  for (const v1::FitResult& fit : study.fits()) {
    out << '\n';
    paragraph("fit: ", fit.law());
    for (const std::string& note : fit.notes()) paragraph("note: ", note);
    print_table(out, Table{kFitColumns, fit_rows(fit)}, OutputFormat::table);
  }
}

void report_row_problems(std::ostream& err, const v1::Study& study) {
  for (int i = 0; i < study.rows_size(); ++i)
    if (!study.rows(i).problem().empty())
      err << study.sweep_id() << " row " << i + 1 << ": " << study.rows(i).problem() << '\n';
}
}  // namespace

void print_study(std::ostream& out, std::ostream& err, const v1::Study& study, bool with_fit, OutputFormat format) {
  report_row_problems(err, study);
  if (format == OutputFormat::json) {
    print_json(out, study);
    return;
  }
  if (!with_fit || format == OutputFormat::table) print_table(out, study_table(study), format);
  if (!with_fit) return;
  if (format == OutputFormat::table)
    print_fits_for_people(out, study);
  else
    print_fits_csv(out, err, study);
}

}  // namespace pipeflow::client
