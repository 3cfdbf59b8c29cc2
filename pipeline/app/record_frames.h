#pragma once

#include <cstdint>

#include "pipeline/db/database.h"
#include "pipeline/io/flight.h"

namespace semexp::app {

// Replaces run.db's `frames` rows with the flight's frames (timestamp, iteration, pose, files),
// attributed to stage run `stage_run_id`, in one transaction.
void RecordFrames(db::Database& db, int64_t stage_run_id, const io::Flight& flight);

}  // namespace semexp::app
