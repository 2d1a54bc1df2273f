#pragma once
// The names of the three textured export materials (mesh_export.cpp's material table),
// written once: the exporters, the avatar's textures (core/avatar) and the daemon's and
// the CLI's texturing all name a material to attach a texture to it.
namespace headcast {

inline constexpr char kSkinMaterial[] = "skin";  // the face: texture tile 0
inline constexpr char kHeadMaterial[] = "head";  // head, neck and eye sockets: tile 1
inline constexpr char kEyesMaterial[] = "eyes";  // sclera and iris (the eyeballs' own UVs)

}  // namespace headcast
