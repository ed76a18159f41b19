#pragma once
// For the queries of store/ only: a collect run's image in pixels, from its parameters (the run table is
// aliased `r`), or the bound parameter ?2 for a run that records no image. Times and work are scaled by
// it to a common image, and every query that scales says it the same way.
#include <string>

namespace volperf::store {

inline const std::string run_image_pixels_sql =
    "coalesce(json_extract(r.parameters, '$.image[0]') * json_extract(r.parameters, '$.image[1]'), ?2)";

}  // namespace volperf::store
