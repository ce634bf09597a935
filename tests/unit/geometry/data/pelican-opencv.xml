<?xml version="1.0"?>
<opencv_storage>
<calibration_time>"Sun Dec 13 2026"</calibration_time>
<nr_of_frames>25</nr_of_frames>
<image_width>752</image_width>
<image_height>480</image_height>
<board_width>9</board_width>
<board_height>6</board_height>
<square_size>2.5000000000000001e-02</square_size>
<flags>0</flags>
<camera_matrix type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    9.8844749999999999e+02 0. 2.9934708999999998e+02 0.
    1.0023447500000000e+03 2.1566086000000001e+02 0. 0. 1.</data></camera_matrix>
<distortion_coefficients type_id="opencv-matrix">
  <rows>5</rows>
  <cols>1</cols>
  <dt>d</dt>
  <data>
    -5.7281000000000004e-01 2.5384000000000001e-01
    1.2850000000000000e-02 8.4499999999999992e-03 0.</data></distortion_coefficients>
<avg_reprojection_error>2.0999999999999999e-01</avg_reprojection_error>
<per_view_reprojection_errors type_id="opencv-matrix">
  <rows>3</rows>
  <cols>1</cols>
  <dt>d</dt>
  <data>
    2.0000000000000001e-01 2.9999999999999999e-01 2.5000000000000000e-01</data></per_view_reprojection_errors>
<extrinsic_parameters type_id="opencv-matrix">
  <rows>3</rows>
  <cols>6</cols>
  <dt>d</dt>
  <data>
    4.1702200470257400e-01 7.2032449344215810e-01 1.1437481734488664e-04
    3.0233257263183977e-01 1.4675589081711304e-01 9.2338594768797799e-02
    1.8626021137767090e-01 3.4556072704304774e-01 3.9676747423066994e-01
    5.3881673400335695e-01 4.1919451440329480e-01 6.8521950039675950e-01
    2.0445224973151743e-01 8.7811743639094542e-01 2.7387593197926163e-02
    6.7046751017840223e-01 4.1730480236712697e-01 5.5868982844575166e-01</data></extrinsic_parameters>
</opencv_storage>
