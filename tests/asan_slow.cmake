# The tests left out of the ASan + UBSan job (scripts/sanitize.sh): ctest
# label `asan_slow`, set after gtest_discover_tests by the directories'
# TEST_INCLUDE_FILES (tests/tuning, tests/cli). They run whole tuning and
# Pareto searches, the exported C controller against the simulator, or many
# full simulations through the petune executable: one paper-example
# simulation takes ~5 s in that build (-O1, the Eigen::Dynamic kernel,
# ASan + UBSan + libFuzzer's coverage counters; ~3 ms per RK4 step against
# ~2 µs in Release), so these alone would take over an hour. They all run in
# the Release ctest; the code they exercise beyond the simulator (which the
# core tests cover under ASan) is the search drivers, the journal and the
# export. A name not found (a renamed test) is ignored: it then runs under
# ASan, slower but still checked.
set(PETUNE_ASAN_SLOW_TESTS
  [=[Run.DeterministicAcrossThreadCounts]=]
  [=[Run.NloptDeterministicAcrossThreadCounts]=]
  [=[Run.StopAndResumeEqualsUninterrupted]=]
  [=[Run.KillAndResumeEqualsUninterrupted]=]
  [=[Run.ResumeRejectsADifferentSpec]=]
  [=[Run.ResumeWithALargerBudgetExtendsTheRun]=]
  [=[Run.BestJsonReproducesTheMetrics]=]
  [=[Run.PaperTuneSpecBeatsThePaperDesign]=]
  [=[Run.FirstEvaluationIsExactlyTheStartingDesign]=]
  [=[DecayFit.MetricsOfAPetmCRunSitNextToPhi8]=]
  [=[CeresTuning.ReducesIseOnThePaperExample]=]
  [=[Design.LargerGuaranteedPeriodsAtTheRequiredDecayRate]=]
  [=[ParetoRun.IdenticalFrontsWithOneAndTwoThreads]=]
  [=[ParetoRun.OtherAlgorithmsRun]=]
  [=[ParetoRun.ResumeEqualsUninterruptedRun]=]
  [=[ParetoRun.EpsilonSweepEvaluatesThroughTheLogAndResumes]=]
  [=[ParetoRun.InitialDesignsJoinTheFirstPopulation]=]
  [=[ParetoRun.ThreeObjectivesWithPetmC]=]
  [=[ParetoRun.PruningChangesNeitherTheSearchNorTheFront]=]
  [=[ParetoRun.ResumeWithALargerBudgetExtendsTheRun]=]
  [=[ParetoExport.JsonRoundTripReproducesMetricsAndHeaderCompiles]=]
  [=[ExportC.PaperExampleMatchesSimulator]=]
  [=[ExportC.PaperExamplePetmCMatchesSimulator]=]
  [=[ExportC.HeterogeneousExampleMatchesSimulator]=]
  [=[ExportC.OutputBasedPetmBMatchesSimulator]=]
  [=[ExportC.OptionsMatchSimulator]=]
  [=[ExportC.FeedthroughAndLeaderTermsMatchSimulator]=]
  [=[ExportC.SanitizedBuildMatchesSimulator]=]
  [=[ExportC.ComparisonDetectsADifferentController]=]
  [=[ExportC.DeployDocSkeletonCompiles]=]
  [=[ExportC.InvalidProblemIsAnInputErrorNamingTheField]=]
  [=[ExportC.ReadableJsonKeepsRowsOnOneLine]=]
  [=[ExportC.ExportSources]=]
  [=[Cli.ExportSimulateDirectoryAndDesignResult]=]
  [=[Cli.ReproduceConfirmsEveryTrendOfThePaper]=]
  [=[Cli.ParetoReferenceJsonAndReport]=]
  [=[Plot.DrawsEveryFigureAsPngWithItsScript]=]
  [=[Plot.SvgIntoOut]=]
  [=[Plot.TuneDirectoryProgressAndTheTunedDesign]=]
  [=[Plot.ParetoDirectoryFrontAndPickedDesigns]=]
  [=[Plot.WithoutGnuplotWritesScriptsAndSucceeds]=]
  [=[Plot.BadDirectoriesExitTwoWithOneLine]=]
  [=[Plot.AMovedDirectoryIsRedrawnFromItsScripts]=]
  [=[Plot.TwoOutputsKeepTheKeyAndTheToleranceLines]=]
  [=[Plot.ReadsQuotedFieldsAndCrlfLines]=]
  [=[Feasibility.WorkingDesignsAreFeasible]=]
  [=[Extend.AuglagRunExtendedWithBudgetEqualsUninterrupted]=]
  [=[ParetoRun.IslandsAndInitialSamplesAreDeterministic]=]
  [=[RunDirectory.SecondWriterIsRefused]=]
  [=[RunDirectory.LateSpecErrorKeepsThePreviousRun]=]
  [=[RunDirectory.NewRunClearsThePreviousOutputsBeforeItsJournal]=]
  [=[RunDirectory.DamagedJournalIsBadInput]=]
  [=[RunDirectory.StrictNumbers]=]
  [=[RobustnessStudy.OutcomesAreTheScenariosOwnSimulations]=]
  [=[RobustnessStudy.SameStudyOnOneThreadAndTwo]=]
  [=[RobustnessStudy.WorstMarginNamesItsScenario]=]
  [=[RobustnessCli.WritesTheStudyAndItsScenarios]=]
  # Issue 31's end-to-end cases (whole runs through the executable).
  [=[CliMemory.DelayBeyondTheHorizonRunsAtOnce]=]
  [=[CliMemory.DelayThatDoesNotFitIsRefusedNamingIt]=]
  [=[CliMemory.TrajectoriesThatDoNotFitAreRefusedNamingTheHorizon]=]
  [=[Hostile.SignalDuringTheFirstSimulationStopsAtOnce]=]
  [=[Hostile.LinksInTheRunDirectoryAreNotFollowed]=]
  [=[Hostile.TuneIntoAParetoDirectoryExportsTheTunedDesign]=]
  [=[Hostile.OutputsStoppedHalfWayAreNotReadAsASet]=]
  [=[Hostile.FileSizeLimitIsReportedNotAKill]=]
  [=[Hostile.DiskFullOnResumeIsNotADamagedJournal]=]
  [=[Hostile.DeletingTheLockFileDoesNotLetASecondRunIn]=]
  [=[Hostile.JournalThatIsADirectoryIsRefusedFirst]=]
  [=[Hostile.ANewRunRemovesAKilledRunsTemporaries]=]
  [=[Hostile.AnEndlessRunBlamesItsOwnField]=]
  [=[Hostile.NumbersOutOfRangeAreRefusedNotReplaced]=]
  [=[Hostile.MessagesStayPrintableAndBounded]=]
  [=[Hostile.AJournalFromBeforeANewParameterResumes]=]
  [=[Hostile.LargeNetworksReadBackWhatTheyWrite]=]
  [=[Hostile.OutOfMemoryWhileReadingIsAnErrorNotACrash]=]
  [=[Hostile.SignalWhileWritingFinishesTheOutputsFirst]=]
  # Issue 27's end-to-end cases.
  [=[NewUser.SimulateTableKeepsLargeCountsApart]=]
  [=[NewUser.WroteLineNamesEveryFileWritten]=]
  [=[NewUser.MessagesWriteNumbersAndRulesPlainly]=]
  [=[NewUser.CheckWarnsOfAStepSimulateWouldDivergeAt]=]
)
foreach(name IN LISTS PETUNE_ASAN_SLOW_TESTS)
  set_tests_properties("${name}" PROPERTIES LABELS asan_slow)
endforeach()
