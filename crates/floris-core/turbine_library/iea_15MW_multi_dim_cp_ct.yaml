turbine_type: 'iea_15MW_multi_dim_cp_ct'
hub_height: 150.0
rotor_diameter: 242.24
TSR: 8.0
multi_dimensional_cp_ct: True
power_thrust_table:
  ref_air_density: 1.225
  ref_tilt: 6.0
  cosine_loss_exponent_yaw: 1.88
  cosine_loss_exponent_tilt: 1.88
  # Note that the multidimensional data provided here is fictional and does not represent a real
  # wind turbine.
  power_thrust_data_file: 'iea_15MW_multi_dim_Tp_Hs.csv'
