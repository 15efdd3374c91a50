// The files of apps/report/assets, embedded at build time (cmake/embed_assets.cmake).
#pragma once

namespace spatialchain::report {

struct EmbeddedAsset {
  const char* name;  // file name; nullptr ends the table
  const char* text;
};

const EmbeddedAsset* EmbeddedAssets();

}  // namespace spatialchain::report
