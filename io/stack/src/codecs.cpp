// The registry of stage codecs (codec.hpp): one line per stage type. A new type T is its codec file
// src/T_codec.cpp, defining T_codec(), and its line below (docs/stack-format.md, "Stage types").
#include "codec.hpp"

namespace ffd::io::detail {

StageCodec bernstein_codec();
StageCodec twist_codec();
StageCodec taper_codec();
StageCodec bend_codec();
StageCodec stretch_codec();
StageCodec blend_codec();
StageCodec skin_codec();
StageCodec shape_by_example_codec();

const std::vector<StageCodec>& stage_codecs() {
  static const std::vector<StageCodec> codecs{
      bernstein_codec(), twist_codec(), taper_codec(), bend_codec(), stretch_codec(), blend_codec(), skin_codec(),
      shape_by_example_codec(),
  };
  return codecs;
}

}  // namespace ffd::io::detail
