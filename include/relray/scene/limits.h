// Bounds the loader enforces so that every accepted scene can be rendered faithfully:
// Embree traces in single precision, and every buffer must fit in memory.
#pragma once

#include <cstdint>

namespace relray::scene {

// |coordinate| of any position, centre, corner or vertex, in scene units. Embree rejects
// ray origins beyond ~1.8e19 and float spacing there is already ~1e5 units at 1e12.
inline constexpr double kMaxCoordinate = 1e12;
// Smallest feature (sphere radius, box edge) relative to the object's largest coordinate
// magnitude (at least 1e-24): below this, float rounding of the position is a sizeable
// part of the object. Scale-free, so millimetre and astronomical scenes both work.
inline constexpr double kMinRelativeFeature = 1e-6;
// Pixels per image (8192 x 8192): each pixel holds up to 16 float channels and 2 doubles.
inline constexpr long long kMaxPixels = 8192LL * 8192LL;
inline constexpr long long kMaxSpp = 1LL << 24;
// render.replicas: at most this many independent patterns per pixel (more buy nothing:
// the noise estimate's degrees of freedom, replicas - 1, are plenty by then).
inline constexpr long long kMaxReplicas = 1024;
// Cryptomatte ranks per AOV (output.cryptomatte_depth): two per RGBA layer, so at most 16
// layers (CryptoObject00 to CryptoObject15); 6 is the usual default.
inline constexpr long long kMaxCryptomatteDepth = 32;
// Observer-frame wavelength nodes: 4096 is ~0.1 nm spacing, far finer than the 1 nm CMFs.
inline constexpr long long kMaxSpectralSamples = 4096;
// Wavelengths of the spectral EXR (one float channel each).
inline constexpr long long kMaxSpectralWavelengths = 4096;
// Temperatures in kelvin: a sanity bound (hotter than any physical blackbody source a
// scene would hold). Radiance beyond double's range at extreme Doppler factors is
// handled at render time: such samples are clamped to the float maximum and counted.
inline constexpr double kMaxTemperature = 1e12;
// Illuminance (lux), emitter and background scales: a sanity bound that keeps the
// spectral weights' products finite.
inline constexpr double kMaxScale = 1e30;
// Planes per scene: each is intersected analytically by every ray, beside the BVH, so
// their number multiplies the cost of every ray (render time stays linear in
// pixels x spp x lights only with a bounded count).
inline constexpr int kMaxPlanes = 64;
// Bytes of a scene or worldline file. Reading stops here instead of running out of memory
// (a scene named /dev/zero, or a wrong file); the parsed JSON needs several times its text,
// so 256 MiB of text (some 5 million inline mesh triangles) is already a large machine.
inline constexpr std::uint64_t kMaxInputFileBytes = 256ull << 20;

} // namespace relray::scene
