// Photon transfer (EMVA 1288 §6): a uniform patch at many exposures through the radiometry
// and the sensor; the temporal variance against the mean gives back the system gain K (slope)
// and the read noise (intercept), and the mean is linear in exposure until the full well.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "render/optics.h"
#include "render/sensor.h"

namespace ringsim {
namespace {

constexpr int kSize = 128;  // 16384 pixels: 1.1 % relative error per variance estimate

SensorSettings TestSensor() {
  SensorSettings s;
  s.quantum_efficiency = 0.6;
  s.full_well_e = 13500;
  s.read_noise_e = 13;
  s.dark_current_e_per_s = 125;
  s.dsnu_e = 2;
  s.prnu = 0.01;
  s.gain_dn_per_e = 0.3;
  s.black_level_dn = 16;
  s.bit_depth = 12;  // 16 + 0.3 * 13500 = 4066 < 4095: the ADC does not clip before the well
  s.output_bit_depth = 16;
  s.fixed_pattern_seed = 7;
  return s;
}

struct PatchStats {
  double mean_dn = 0;       // mean of the two frames, black level included
  double temporal_var = 0;  // var(A - B) / 2: fixed patterns cancel
};

PatchStats MeasurePatch(double exposure_us, const SensorSettings& sensor, uint64_t seed) {
  // Paper white under the default light, through the default lens, on axis (no vignetting).
  LightSettings light;
  OpticsSettings optics;
  optics.vignetting = VignettingModel::kNone;
  const double radiance = LambertianRadiance(0.9, light.illuminance_lux);
  const double irradiance = AxialPixelIlluminanceLux(radiance, optics);
  const ImageF irr(kSize, kSize, static_cast<float>(irradiance));
  const ImageF electrons = IrradianceToElectrons(irr, light, optics, sensor, exposure_us);
  const SensorOutput a = ApplySensor(electrons, sensor, exposure_us, seed);
  const SensorOutput b = ApplySensor(electrons, sensor, exposure_us, seed + 1000003);
  double sum = 0, sum_d = 0, sum_d2 = 0;
  const size_t n = a.raw_dn.size();
  for (size_t i = 0; i < n; ++i) {
    const double ya = a.raw_dn.data()[i], yb = b.raw_dn.data()[i];
    sum += 0.5 * (ya + yb);
    sum_d += ya - yb;
    sum_d2 += (ya - yb) * (ya - yb);
  }
  PatchStats s;
  s.mean_dn = sum / n;
  s.temporal_var = 0.5 * (sum_d2 / n - (sum_d / n) * (sum_d / n));
  return s;
}

double ElectronsPerUs() {
  LightSettings light;
  OpticsSettings optics;
  const double irradiance = AxialPixelIlluminanceLux(LambertianRadiance(0.9, light.illuminance_lux), optics);
  return irradiance * ElectronsPerPixelLux(light, optics, TestSensor(), 1.0);
}

TEST(SensorPhotonTransfer, SlopeIsGainAndInterceptIsReadNoise) {
  const SensorSettings sensor = TestSensor();
  // Exposures from the dark floor up to ~70 % of the full well (about 2 e-/us here).
  const double e_per_us = ElectronsPerUs();
  ASSERT_GT(e_per_us, 0.5);
  std::vector<double> exposures_us;
  for (double fraction : {0.0005, 0.002, 0.01, 0.03, 0.08, 0.15, 0.25, 0.4, 0.55, 0.7}) {
    exposures_us.push_back(fraction * sensor.full_well_e / e_per_us);
  }
  ASSERT_GE(exposures_us.size(), 8u);
  // Weighted least squares var = a + K (mean - black), weights 1 / var^2 (the variance of a
  // sample variance is proportional to its square).
  double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  uint64_t seed = 11;
  for (double t : exposures_us) {
    const PatchStats p = MeasurePatch(t, sensor, seed++);
    const double x = p.mean_dn - sensor.black_level_dn;
    const double y = p.temporal_var;
    const double w = 1.0 / (y * y);
    sw += w;
    sx += w * x;
    sy += w * y;
    sxx += w * x * x;
    sxy += w * x * y;
  }
  const double slope = (sw * sxy - sx * sy) / (sw * sxx - sx * sx);
  const double intercept = (sy - slope * sx) / sw;
  // EMVA 1288: intercept = K^2 sigma_d^2 + 1/12 (quantisation).
  const double read_noise_fit_e = std::sqrt(std::max(0.0, intercept - 1.0 / 12.0)) / slope;
  EXPECT_NEAR(slope / sensor.gain_dn_per_e, 1.0, /*gain_tol=*/0.05) << "slope " << slope;
  EXPECT_NEAR(read_noise_fit_e / sensor.read_noise_e, 1.0, /*read_noise_tol=*/0.10)
      << "intercept " << intercept;
}

TEST(SensorPhotonTransfer, MeanIsLinearUntilFullWellThenClips) {
  const SensorSettings sensor = TestSensor();
  const double e_per_us = ElectronsPerUs();
  const double saturation_us = sensor.full_well_e / e_per_us;
  uint64_t seed = 101;
  // Below the well: mean = black + K (mu t + dark t), within 0.5 % of the signal + 0.5 DN.
  for (double fraction : {0.05, 0.2, 0.4, 0.6, 0.8, 0.9}) {
    const double t = fraction * saturation_us;
    const PatchStats p = MeasurePatch(t, sensor, seed++);
    const double expected_e = e_per_us * t + sensor.dark_current_e_per_s * t * 1e-6;
    const double expected_dn = sensor.black_level_dn + sensor.gain_dn_per_e * expected_e;
    EXPECT_NEAR(p.mean_dn, expected_dn, 0.005 * (expected_dn - sensor.black_level_dn) + 0.5)
        << "exposure " << t << " us";
  }
  // Beyond it: the mean stays at black + K full_well whatever the exposure.
  const double clip_dn = sensor.black_level_dn + sensor.gain_dn_per_e * sensor.full_well_e;
  for (double fraction : {1.3, 2.0, 5.0}) {
    const PatchStats p = MeasurePatch(fraction * saturation_us, sensor, seed++);
    EXPECT_NEAR(p.mean_dn, clip_dn, 0.5) << "exposure " << fraction << " x saturation";
    // Only read noise remains: variance K^2 sigma_d^2 + 1/12, far below the shot noise.
    const double read_var = std::pow(sensor.gain_dn_per_e * sensor.read_noise_e, 2) + 1.0 / 12;
    EXPECT_NEAR(p.temporal_var / read_var, 1.0, 0.1);
  }
}

TEST(SensorPhotonTransfer, AdcClipsAtBitDepth) {
  SensorSettings sensor = TestSensor();
  sensor.bit_depth = 10;  // 1023 DN < 16 + 0.3 * 13500
  sensor.output_bit_depth = 8;
  const ImageF electrons(16, 16, 12000.0f);
  SensorCounters stats;
  const SensorOutput out = ApplySensor(electrons, sensor, 1000, 5, 0, &stats);
  for (size_t i = 0; i < out.raw_dn.size(); ++i) {
    EXPECT_EQ(out.raw_dn.data()[i], 1023);
    EXPECT_EQ(out.out8.data()[i], 255);
  }
  EXPECT_EQ(stats.adc_clipped_pixels, 256);
}

TEST(SensorPhotonTransfer, DarkFrameHasBlackLevelAndDarkSignal) {
  SensorSettings sensor = TestSensor();
  const double exposure_us = 40000;  // 5 e- of dark signal
  const ImageF zero(kSize, kSize, 0.0f);
  const SensorOutput out = ApplySensor(zero, sensor, exposure_us, 3);
  double sum = 0;
  for (size_t i = 0; i < out.raw_dn.size(); ++i) sum += out.raw_dn.data()[i];
  const double expected =
      sensor.black_level_dn + sensor.gain_dn_per_e * sensor.dark_current_e_per_s * exposure_us * 1e-6;
  EXPECT_NEAR(sum / out.raw_dn.size(), expected, 0.1);
}

}  // namespace
}  // namespace ringsim
