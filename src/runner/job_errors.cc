#include "runner/job_errors.h"

#include "core/errors.h"

namespace railstab::jobs {

ClassifiedError Classify(std::exception_ptr error) {
  try {
    std::rethrow_exception(error);
  } catch (const InvalidArgument& e) {
    return {ErrorCode::kInvalidArgument, e.what()};
  } catch (const ResourceExhausted& e) {
    return {ErrorCode::kResourceExhausted, e.what()};
  } catch (const Cancelled& e) {
    return {ErrorCode::kCancelled, e.what()};
  } catch (const NotFound& e) {
    return {ErrorCode::kNotFound, e.what()};
  } catch (const FailedPrecondition& e) {
    return {ErrorCode::kFailedPrecondition, e.what()};
  } catch (const Unavailable& e) {
    return {ErrorCode::kUnavailable, e.what()};
  } catch (const std::exception& e) {
    return {ErrorCode::kInternal, e.what()};
  } catch (...) {
    return {ErrorCode::kInternal, "unknown error"};
  }
}

}  // namespace railstab::jobs
