#pragma once
/// EMG tables (CSV: a header "time,<channel>,..." then one row per sample) and
/// the envelope processing of the seed paper: band-pass, full-wave
/// rectification, low-pass envelope, normalisation to the maximum over all
/// processed trials (docs/theory.md eqs. 44–46).
#include <string>
#include <vector>

#include "sprintsim/trial/storage.hpp"

namespace sprintsim::trial {

/// Reads an EMG CSV into a Table (labels = channels). Checks every row's
/// width, numbers only, strictly increasing time.
Table read_emg_csv(const std::string& path);
Table read_emg_csv_string(const std::string& content, const std::string& file);
void write_emg_csv(const std::string& path, const Table& emg);

struct EmgOptions {
  double band_low = 20.0, band_high = 450.0;  ///< band-pass [Hz]; band_high ≥ fs/2 skips its low-pass part
  double envelope_cutoff = 20.0;              ///< [Hz]
  int order = 4;                              ///< each Butterworth, applied zero-lag
};

/// Band-pass → |·| → low-pass, per channel, on a uniformly sampled table.
Table emg_envelope(const Table& raw, const EmgOptions& options = {});

/// Divides every channel by its maximum over all the given envelopes
/// (channels matched by name), in place; returns the maxima used.
std::vector<double> normalise_emg(std::vector<Table*> envelopes);

/// The mean sampling rate of a table, after checking that it is uniform: every
/// step within `tolerance` (relative) of the first, which allows times rounded
/// in the file but catches a missing or repeated sample
/// (InputError naming the file and the first offending row otherwise).
double uniform_rate(const Table& t, double tolerance = 0.05);

}  // namespace sprintsim::trial
