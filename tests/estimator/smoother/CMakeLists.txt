navfuse_test_program(smoother_tests
  SOURCES
    ../../test_util.cc
    smoother_test.cc
    field_residual_test.cc
    knot_increments_test.cc
  LIBS navfuse::smoother navfuse::jobs navfuse::simulation
  ACCURACY
    Smoother.GyroPitchKeepsTheAhrsAccelResponseOutOfSa
    Smoother.LeverArmIsNotShrunkByGyroNoiseOnLongDrives
    Smoother.LeverArmIsNotShrunkOnAQuietRoad
    Smoother.TransientFieldsAreLeftOutOfTheCalibration
    Smoother.ReceiverVelocityPinsSpeedTimeOffsetAndHeading
    Smoother.SlowAccelErrorRaisesTheBiasWalk
    Smoother.SeveralDefaultNoiseDrivesMeetTheAccuracyTargets
    Smoother.ReportedSigmaCoversTruthOverSeeds
    Smoother.FortyMinuteTownDrivesMeetEveryTarget)
