# Compile-failure tests of the transfer layer (LABELS transfer): a mismatched Transferred<Policy, Map>
# composition must not compile, and the diagnostics must name the disagreeing sizes (the
# SizesAgree... helpers carry them as template arguments). Each test runs the compiler with
# -fsyntax-only on one file of tests/transfer/compile_fail/ (armxfer_compile_test, tests/CMakeLists.txt).
# Included by tests/CMakeLists.txt.
armxfer_compile_test(transfer compile_control_compiles control_compiles.cpp -DEXPECT_SUCCESS=1)
armxfer_compile_test(transfer mismatch_env_dof_does_not_compile env_dof_mismatch.cpp
  "-DEXPECT=SizesAgreeMappingTargetDofVsEnvDof<4, 3>@@the mapping's target-arm dof \\(Got\\) differs from the environment's dof \\(Expected\\)")
armxfer_compile_test(transfer mismatch_act_dim_does_not_compile act_dim_mismatch.cpp
  "-DEXPECT=SizesAgreePolicyActDimVsMappingSourceDof<3, 2>@@the policy's act_dim \\(Got\\) differs from the mapping's source-arm dof \\(Expected\\)")
armxfer_compile_test(transfer mismatch_task_does_not_compile task_mismatch.cpp
  "-DEXPECT=SizesAgreePolicyTaskDimVsEnvTaskDim<2, 8>@@the policy's task block size \\(Got\\) differs from the environment's task_dim")
armxfer_compile_test(transfer mismatch_learned_env_dof_does_not_compile learned_env_dof_mismatch.cpp
  "-DEXPECT=SizesAgreeMappingTargetDofVsEnvDof<4, 3>@@target-arm dof")
# The UNN baseline (transfer/unn.hpp): a wrong composition of encoder, task module and decoder.
armxfer_compile_test(transfer unn_control_compiles unn_control_compiles.cpp -DEXPECT_SUCCESS=1)
armxfer_compile_test(transfer unn_decoder_out_mismatch_does_not_compile unn_decoder_out_mismatch.cpp
  "-DEXPECT=SizesAgreeUnnDecoderOutDimVsDof<3, 2>@@the decoder's out_dim \\(Got\\) differs from Dof \\(Expected\\)")
armxfer_compile_test(transfer unn_latent_mismatch_does_not_compile unn_latent_mismatch.cpp
  "-DEXPECT=SizesAgreeUnnTaskModuleInDimVsLatentPlusTaskDim<7, 6>@@the task module's in_dim \\(Got\\) differs from the encoder's out_dim \\+ TaskDim \\(Expected\\)")
