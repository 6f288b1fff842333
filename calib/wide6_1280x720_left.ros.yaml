image_width: 1280
image_height: 720
camera_name: left
camera_matrix:
  rows: 3
  cols: 3
  data: [620.0, 0.0, 641.5, 0.0, 620.5, 358.0, 0.0, 0.0, 1.0]
distortion_model: equidistant
distortion_coefficients:
  rows: 1
  cols: 4
  data: [0.021, -0.012, 0.0031, -0.0009]
rectification_matrix:
  rows: 3
  cols: 3
  data: [0.9998998492821252, -0.004197408731595305, -0.013515663710047327, 0.00418387999872772,
    0.9999907180211737, -0.0010290868056783429, 0.01351985775588667, 0.0009724358268300054,
    0.9999081296873344]
projection_matrix:
  rows: 3
  cols: 4
  data: [636.3471814640952, 0.0, 653.5085067749023, 0.0, 0.0, 636.3471814640952, 360.2837600708008,
    0.0, 0.0, 0.0, 1.0, 0.0]
