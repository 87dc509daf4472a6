navfuse_test_program(simulation_tests
  SOURCES
    ../../test_util.cc
    simulator_test.cc
    faults_test.cc
  LIBS navfuse::simulation navfuse::jobs
  DRIVE
    Faults.GpsJumpsAreRemovedAndDoNotMoveTheTrajectoryElsewhere
    Faults.FrozenGpsWhileDrivingIsRemovedAndBridged
    Faults.TwoMinuteGpsDropoutIsBridged
    Faults.ImuGapOfFiveSeconds
    Faults.DuplicatedImuLinesAreKeptByTheReaderAndHarmless
    Faults.OutOfOrderImuLinesAreReorderedAndHarmless
    Faults.ClockJumpBackIsRepairedFromTheArrivalOrder
    Faults.MagneticSpikeIsFlaggedAndIgnored
    Faults.MagneticSpikeInTheCirclesDoesNotSpoilTheCalibration
    Faults.NoGpsAtAll)
