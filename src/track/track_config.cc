#include "track/track_config.h"

#include "core/validate.h"

namespace railstab {

namespace {
class StraightTrack final : public TrackIrregularity {
 public:
  double Alignment(double) const override { return 0; }
};
}  // namespace

std::shared_ptr<const TrackIrregularity> TrackConfig::Build(std::string_view prefix) const {
  switch (source) {
    case Source::kNone:
      return std::make_shared<StraightTrack>();
    case Source::kTable:
      return std::make_shared<TabulatedIrregularity>(distance, alignment,
                                                     JoinField(prefix, "file"));
    case Source::kSpectrum:
      break;
  }
  spectrum.Validate(prefix);
  return std::make_shared<SpectralIrregularity>(spectrum);
}

}  // namespace railstab
