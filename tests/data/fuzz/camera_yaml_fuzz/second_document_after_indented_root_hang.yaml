%YAML:1.0
---%YAML 1.0dth: 1280
i---e_height: 720
camera_matrix: !!opencv-mat
   cols: -----------------------------------------------------.11,
--image_width: 1280
i---e_hei0.21
