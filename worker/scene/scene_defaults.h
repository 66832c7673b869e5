#pragma once
// The defaults of the scene (those stated in scene.proto), applied to the fields a user left unset.
#include "pipeflow/v1/scene.pb.h"

namespace pipeflow::scene {

// D / d when neither pipe.diameter nor pipe.diameter_ratio is given.
inline constexpr double kDefaultDiameterRatio = 4.0;

// The scene with every unset field that has a fixed default filled in. Required fields (run.duration,
// the particle count, a texture's wavelength) stay unset; defaults that follow from other fields
// (run.timestep, measure.slabs, measure.settle_time) are filled by prepare_scene from the core.
v1::Scene with_defaults(const v1::Scene& given);

// The texture a Texture message selects, or nullptr for none.
const v1::BeadTexture* selected_beads(const v1::Texture& texture);
v1::BeadTexture* selected_beads(v1::Texture& texture);

}  // namespace pipeflow::scene
