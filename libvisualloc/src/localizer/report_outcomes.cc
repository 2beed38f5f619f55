#include "visualloc/localizer/report_outcomes.h"

namespace visualloc {

const char* tagReasonName(TagReason r) {
  switch (r) {
    case TagReason::kUsed: return tagVerdictName(TagVerdict::kUsed);  // the joint pose's verdicts: its names
    case TagReason::kNotInMap: return tagVerdictName(TagVerdict::kNotInMap);
    case TagReason::kNoPose: return tagVerdictName(TagVerdict::kNoPose);
    case TagReason::kImplausible: return tagVerdictName(TagVerdict::kImplausible);
    case TagReason::kOutlierCluster: return tagVerdictName(TagVerdict::kOutlierCluster);
    case TagReason::kHighResidual: return tagVerdictName(TagVerdict::kHighResidual);
    case TagReason::kTooFar: return tagVerdictName(TagVerdict::kTooFar);
    case TagReason::kGated: return "gated";
    case TagReason::kWithheld: return "withheld";
  }
  return "?";
}

TagReason tagReasonOf(TagVerdict v) {
  switch (v) {
    case TagVerdict::kUsed: return TagReason::kUsed;
    case TagVerdict::kNotInMap: return TagReason::kNotInMap;
    case TagVerdict::kNoPose: return TagReason::kNoPose;
    case TagVerdict::kImplausible: return TagReason::kImplausible;
    case TagVerdict::kOutlierCluster: return TagReason::kOutlierCluster;
    case TagVerdict::kHighResidual: return TagReason::kHighResidual;
    case TagVerdict::kTooFar: return TagReason::kTooFar;
  }
  return TagReason::kNoPose;
}

const char* imageOutcomeName(ImageOutcome o) {
  switch (o) {
    case ImageOutcome::kNotProcessed: return "not_processed";
    case ImageOutcome::kApplied:
    case ImageOutcome::kGated:
    case ImageOutcome::kInitialized:
    case ImageOutcome::kRelocalized:
    case ImageOutcome::kTooOld:
    case ImageOutcome::kIgnoredLost: break;  // the filter's names, below
    case ImageOutcome::kNoTags: return "no_tags";
    case ImageOutcome::kNoMeasurement: return "no_measurement";
    case ImageOutcome::kOdometryMode: return "odometry_mode";
    case ImageOutcome::kDiskRejected: return "disk_rejected";
    case ImageOutcome::kBadImage: return "bad_image";
    case ImageOutcome::kUnknownCamera: return "unknown camera index";
    case ImageOutcome::kWaitingForIntrinsics: return "waiting for intrinsics";
    case ImageOutcome::kDropped: return "dropped";
    case ImageOutcome::kNotFused: return "not fused";
    case ImageOutcome::kFailed: return "failed";
  }
  switch (o) {
    case ImageOutcome::kApplied: return measurementOutcomeName(MeasurementOutcome::kApplied);
    case ImageOutcome::kGated: return measurementOutcomeName(MeasurementOutcome::kGated);
    case ImageOutcome::kInitialized: return measurementOutcomeName(MeasurementOutcome::kInitialized);
    case ImageOutcome::kRelocalized: return measurementOutcomeName(MeasurementOutcome::kRelocalized);
    case ImageOutcome::kTooOld: return measurementOutcomeName(MeasurementOutcome::kTooOld);
    case ImageOutcome::kIgnoredLost: return measurementOutcomeName(MeasurementOutcome::kIgnoredLost);
    default: return "?";
  }
}

ImageOutcome imageOutcomeOf(MeasurementOutcome o) {
  switch (o) {
    case MeasurementOutcome::kApplied: return ImageOutcome::kApplied;
    case MeasurementOutcome::kGated: return ImageOutcome::kGated;
    case MeasurementOutcome::kInitialized: return ImageOutcome::kInitialized;
    case MeasurementOutcome::kRelocalized: return ImageOutcome::kRelocalized;
    case MeasurementOutcome::kTooOld: return ImageOutcome::kTooOld;
    case MeasurementOutcome::kIgnoredLost: return ImageOutcome::kIgnoredLost;
  }
  return ImageOutcome::kNotProcessed;
}

std::string outcomeText(ImageOutcome o, const std::string& detail) {
  return detail.empty() ? std::string(imageOutcomeName(o)) : std::string(imageOutcomeName(o)) + ": " + detail;
}

std::string reasonText(TagReason r, const std::string& detail) {
  return detail.empty() ? std::string(tagReasonName(r)) : std::string(tagReasonName(r)) + ": " + detail;
}

}  // namespace visualloc
