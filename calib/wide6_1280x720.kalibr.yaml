cam0:
  camera_model: pinhole
  intrinsics: [620.0, 620.5, 641.5, 358.0]
  distortion_model: equidistant
  distortion_coeffs: [0.021, -0.012, 0.0031, -0.0009]
  resolution: [1280, 720]
  cam_overlaps: [1]
cam1:
  T_cn_cnm1:
  - [0.9999915000148749, -0.0010039964930036965, -0.0039989860017646955, -0.063]
  - [0.0009959965070036538, 0.999997500004375, -0.002001992996507361, 0.0002]
  - [0.004000985998264706, 0.0019979930035073394, 0.9999900000174999, 0.0006]
  - [0.0, 0.0, 0.0, 1.0]
  camera_model: pinhole
  intrinsics: [622.0, 622.2, 636.0, 362.5]
  distortion_model: equidistant
  distortion_coeffs: [0.019, -0.01, 0.0027, -0.0008]
  resolution: [1280, 720]
  cam_overlaps: [0]
