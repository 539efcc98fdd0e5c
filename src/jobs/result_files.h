// Result files of a job, written into its folder DATA/jobs/<id>/. Files are
// written to a temporary name and renamed, so a crash never leaves half a
// file under the final name (and a failed write removes the temporary). CSV numbers are printed in the shortest form
// that reads back to the same double. Writers stream, so a long time series
// is never held twice in memory.
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>
#include <vector>

#include "analysis/linear_analysis.h"
#include "core/run_control.h"
#include "optimise/pid_optimisation.h"
#include "railstab/v1/result.pb.h"
#include "solve/linear_simulation.h"

namespace railstab::jobs {

using FileWriter = std::function<void(std::ostream&)>;

void WriteFileAtomically(const std::filesystem::path& path, const FileWriter& write);

// timeseries.csv: jobs/time_series_csv.h, written while the run goes.
// eigenvalues.csv: system,speed,real,imag,frequency_hz,damping_ratio,structural
void WriteEigenvaluesCsv(std::ostream& out, const std::vector<EigenvalueRow>& rows);
// frequency_response.csv: system,frequency_hz,output,magnitude,phase_deg
void WriteFrequencyResponseCsv(std::ostream& out, const std::vector<FrequencyResponseRow>& rows);
// pareto.csv: kp,ki,kd,y_s,phi_s (the final non-dominated set, by increasing y_s)
void WriteParetoCsv(std::ostream& out, const std::vector<ParetoPoint>& points);
// generations.csv: generation,evaluations,hypervolume,best_y_s,best_phi_s,elapsed_s
void WriteGenerationsCsv(std::ostream& out, const std::vector<GenerationRow>& rows);

// Regular files of a folder, by name (temporaries excluded).
std::vector<v1::ResultFile> ListResultFiles(const std::filesystem::path& folder);

}  // namespace railstab::jobs
