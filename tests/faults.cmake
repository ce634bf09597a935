# The fault-injection suite (issue 10) as one list: `ctest -L fault` runs every fault the daemon
# is built to survive, each as its own ctest entry named fault.<area>.<fault>, pointing at the
# test that injects it and asserts the outcome. docs/faults.md is the same list in prose, with
# what the daemon does for each. The tests themselves live with their areas; this file only
# names them. System scenarios (real kernel, real driver) carry the label through
# tests/system/CMakeLists.txt (kFaultScenarios); daemon_run_faults and cli_careless_user carry it
# themselves.
#
# deckhand_fault(NAME PROGRAM GTEST_FILTER): PROGRAM must be a test target of this build;
# flavours that do not build it (e.g. OpenCV-only programs) simply do not list the entry. The
# entry runs through fault_run.cmake, which first checks that every ':'-separated pattern of the
# filter selects at least one test (a renamed test must not turn its entry into a silent pass).
function(deckhand_fault name program filter)
  if(NOT TARGET ${program})
    return()
  endif()
  string(REPLACE ":" "," patterns "${filter}")
  add_test(NAME fault.${name}
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:${program}>
                   "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}" "-DPATTERNS=${patterns}"
                   -P ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/fault_run.cmake)
  set_tests_properties(fault.${name} PROPERTIES LABELS "fault" TIMEOUT 300)
endfunction()

# IMU: garbage, bad checksums, split and paused packets, unplug, stall, impossible values.
deckhand_fault(imu.gx1_garbage_and_pauses test_imu_driver Gx1Driver.SurvivesSplitsGarbageBadChecksumsAndPauses)
deckhand_fault(imu.gx1_unplug test_imu_driver Gx1Driver.UnplugIsReportedAsDisconnect)
deckhand_fault(imu.reconnect_after_unplug test_imu_driver ImuReader.ReconnectsAndRestartsAfterUnplug)
deckhand_fault(imu.stalled_device test_imu_driver ImuReader.StalledDeviceIsDroppedAndRestarted)
deckhand_fault(imu.mip_nack test_imu_driver MipDriver.NackNamesTheStepAndCode)
deckhand_fault(imu.gx1_codec_garbage test_imu_codec Gx1.GarbageAndBadChecksumsAreSkippedAndCounted)
deckhand_fault(imu.mip_codec_garbage test_imu_codec Mip.ResynchronisesAfterGarbageAndBadChecksums:Mip.NonFiniteValuesRejectTheSample)
deckhand_fault(imu.non_finite_and_backwards test_estimation EstimatorInputs.NonFiniteImuIsRejectedAndReported:EstimatorInputs.TimeGoingBackwardsIsRejected:EstimatorInputs.GapIsCountedButPropagated)
deckhand_fault(imu.lost_while_flying test_flight Scenario.ImuLostHandsBackToThePilotAndBlocksEngaging)
deckhand_fault(imu.lost_in_the_daemon test_daemon_pipeline DaemonPipeline.ImuLossWhileHoveringHandsBackToThePilot)
deckhand_fault(serial.unplug_and_stall test_serial SerialLink.*)

# Camera: stall, unplug and return, a different device at the path, ioctl errors, bad buffers.
deckhand_fault(camera.stall test_camera V4l2Camera.NoFrameWithinTheTimeoutIsAStall)
deckhand_fault(camera.unplug_and_return test_camera V4l2Camera.UnplugWaitsForThePipelineThenReconnectsAtTheSameAddresses)
deckhand_fault(camera.other_device_on_reconnect test_camera V4l2Camera.ADifferentDeviceAtThePathIsNotAcceptedOnReconnect)
deckhand_fault(camera.ioctl_error_mid_stream test_camera V4l2Camera.IoctlErrorMidStreamMeansReopen)
deckhand_fault(camera.flagged_buffers test_camera V4l2Camera.FlaggedBuffersAreFrameErrorsAndGoStraightBack:V4l2Camera.SequenceGapsAreCountedAsDroppedFrames)
deckhand_fault(camera.missing_node test_camera V4l2Camera.MissingNodeIsAnOpenErrorNamingIt)

# Vision and the estimator: frames that cannot be measured, outliers.
deckhand_fault(vision.bad_frames_h test_hmarker HMarkerEstimator.BadFramesAreRejectedCountedAndLogged)
deckhand_fault(vision.broken_poses test_estimation EstimatorInputs.BrokenVisionIsRejected:EstimatorInputs.BadRangeIsRejected)
deckhand_fault(vision.outlier test_estimation ErrorStateEkf.InjectedOutlierIsRejectedAndDoesNotMoveTheEstimate:PerAxisFilter.OutlierRejected)
deckhand_fault(vision.target_lost test_flight Scenario.LostCoastsThenFailsafeThenReacquires:Scenario.FailsafePilotHandsBack)
deckhand_fault(depth.bad_frames test_tof DeckPlane.BadFramesAreReported:DeckPlane.RobustToOutliers)
deckhand_fault(depth.bad_planes test_estimation DeckFusion.BadAndOutlyingSamples)

# CAN: broken transfers (bad CRC, toggle, missed start); error frames and bus-off are the
# can_faults system scenario.
deckhand_fault(can.broken_transfers test_dronecan DroneCan.BrokenTransfersAreRejectedAndCounted)

# PPM and the pilot link: garbage on the encoder link, stale commands, link loss.
deckhand_fault(ppm.link_garbage test_rc PpmLink.ResynchronisesAfterGarbageAndOverlongFrames)
deckhand_fault(ppm.encoder_garbage test_ppm_encoder_sim EncoderSim.RecoversAfterGarbageWithoutAGlitch:EncoderSim.CountsBadAndRejectedPacketsAndKeepsTheGoodValues)
deckhand_fault(ppm.encoder_failsafe test_ppm_encoder_sim EncoderSim.FailsafeHoldSendsFailsafeValuesAfterTheTimeout:EncoderSim.FailsafeStopStopsTheTrainAndRestarts)
deckhand_fault(ppm.stale_commands test_drv_ppm PpmSender.HoldModeSendsTheFailsafeFrameWhenStale:PpmSender.FreshCommandsAreMappedStaleOnesAreNotRepeated)
deckhand_fault(ppm.encoder_reconnect test_drv_ppm EncoderEmitter.ReconfiguresAtOnceAfterAReconnection)
deckhand_fault(ppm.bad_sticks test_rc StickMapper.OutOfRangeAndNonFiniteInputsAreCountedNotFlown)
deckhand_fault(pilot.sbus_garbage test_rc SbusDecoder.StreamsResynchronisesAndCounts)
deckhand_fault(pilot.link_loss test_flight PilotInput.ALostLinkHoldsTheLastSwitchesAndNeverOverrides)

# Dumps and sidecars: truncated, bad lines, wrong size.
deckhand_fault(dump.truncated test_replay RawDump.ReadsFramesAndReportsTheTruncatedTail:Timestamps.ErrorsNameFileAndLineAndKeepThePrefix:Truth.FirstFaultNamesTheLineAndKeepsThePrefix)
deckhand_fault(dump.replay_faults test_replay_render ReplayRender.TruncatedDumpKeepsEveryCompleteFrame:ReplayRender.BadTimestampLineStopsThereAndNamesIt:ReplayRender.BadImuLineStopsAtTheFirstFrameItWouldFeed:ReplayRender.WrongSizeOverrideIsAOneLineError)
deckhand_fault(dump.cut_depth test_replay_depth ReplayDepth.ACutDepthDumpKeepsThePlanesBeforeIt)

# Config: every error names file, line, column and key.
deckhand_fault(config.errors test_config TomlReader.ParseErrorNamesFileLineAndColumn:TomlReader.UnknownKeyIsAnErrorWithItsPosition:TomlReader.RangeAndTypeErrorsNameTheKey:TomlReader.ArrayElementErrorsNameTheIndex:DaemonConfig.TypoInThreadSectionIsRejected:DaemonConfig.UnknownSectionIsRejected:DaemonConfig.PriorityOutOfRange:CameraConfig.ErrorsNameTheLineAndKey)
deckhand_fault(config.section_errors test_imu_codec ImuConfig.ErrorsNameTheFileAndKey)
deckhand_fault(config.ppm_errors test_rc PpmConfig.ErrorsNameLineAndKey)
deckhand_fault(config.ekf_errors test_estimation EkfConfig.OutOfRangeAndInconsistentValuesAreErrors)
deckhand_fault(config.control_errors test_control ControlConfig.*)

# MAVLink companion link (issue 21): garbage and corruption on the link, the autopilot's
# heartbeat lost and regained, stale and out-of-order LANDING_TARGET refused; in the ArduCopter
# SITL loop the target covered, late frames and the link dropped (system.sitl.faults, labelled
# fault itself).
deckhand_fault(mavlink.parser_garbage test_telemetry MavlinkParser.ResynchronisesAfterNoiseAndCorruption:MavlinkParser.UnknownMessagesAreRescannedNotTrusted)
deckhand_fault(mavlink.heartbeat_loss test_companion AutopilotLink.TalksToAnAutopilot)
deckhand_fault(mavlink.autopilot_reboot test_telemetry ClockSync.RebootRestartsTheWindow)
