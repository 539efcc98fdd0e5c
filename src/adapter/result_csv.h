// The CSV result files of the library's results, written into a job's folder
// by the job kinds. Numbers are printed in the shortest form that reads back
// to the same double. Writers stream, so a long result is never held twice in
// memory.
#pragma once

#include <ostream>
#include <vector>

#include "analysis/linear_analysis.h"
#include "optimise/pid_optimisation.h"

namespace railstab::jobs {

// timeseries.csv: adapter/time_series_csv.h, written while the run goes.
// eigenvalues.csv: system,speed,real,imag,frequency_hz,damping_ratio,structural
void WriteEigenvaluesCsv(std::ostream& out, const std::vector<EigenvalueRow>& rows);
// frequency_response.csv: system,frequency_hz,output,magnitude,phase_deg
void WriteFrequencyResponseCsv(std::ostream& out, const std::vector<FrequencyResponseRow>& rows);
// pareto.csv: kp,ki,kd,y_s,phi_s (the final non-dominated set, by increasing y_s)
void WriteParetoCsv(std::ostream& out, const std::vector<ParetoPoint>& points);
// generations.csv: generation,evaluations,hypervolume,best_y_s,best_phi_s,elapsed_s
// validation.csv: the selected design on each validation seed.
void WriteValidationCsv(std::ostream& out, const std::vector<SeedRun>& runs);
void WriteGenerationsCsv(std::ostream& out, const std::vector<GenerationRow>& rows);

}  // namespace railstab::jobs
