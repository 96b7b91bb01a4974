# Compile-failure tests of the transfer layer (LABELS transfer): a mismatched Transferred<Policy, Map>
# composition must not compile, and the diagnostics must name the disagreeing sizes (the
# SizesAgree... helpers carry them as template arguments). Each test runs the compiler with
# -fsyntax-only on one file of tests/transfer/compile_fail/ through expect_compile_error.cmake.
# Included by tests/CMakeLists.txt.
set(_xfer_dir "${CMAKE_CURRENT_LIST_DIR}/compile_fail")
set(_xfer_script "${CMAKE_CURRENT_LIST_DIR}/expect_compile_error.cmake")
set(_xfer_includes
    "${PROJECT_SOURCE_DIR}/include|$<JOIN:$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>,|>|$<JOIN:$<TARGET_PROPERTY:Boost::headers,INTERFACE_INCLUDE_DIRECTORIES>,|>")

function(_xfer_compile_test name source)
  add_test(NAME transfer/${name}
           COMMAND "${CMAKE_COMMAND}" "-DCXX=${CMAKE_CXX_COMPILER}" "-DSOURCE=${_xfer_dir}/${source}"
                   "-DINCLUDES=${_xfer_includes}" ${ARGN} -P "${_xfer_script}")
  set_tests_properties(transfer/${name} PROPERTIES LABELS transfer TIMEOUT 300)
endfunction()

_xfer_compile_test(compile_control_compiles control_compiles.cpp -DEXPECT_SUCCESS=1)
_xfer_compile_test(mismatch_env_dof_does_not_compile env_dof_mismatch.cpp
  "-DEXPECT=SizesAgreeMappingTargetDofVsEnvDof<4, 3>@@the mapping's target-arm dof \\(Got\\) differs from the environment's dof \\(Expected\\)")
_xfer_compile_test(mismatch_act_dim_does_not_compile act_dim_mismatch.cpp
  "-DEXPECT=SizesAgreePolicyActDimVsMappingSourceDof<3, 2>@@the policy's act_dim \\(Got\\) differs from the mapping's source-arm dof \\(Expected\\)")
_xfer_compile_test(mismatch_task_does_not_compile task_mismatch.cpp
  "-DEXPECT=SizesAgreePolicyTaskDimVsEnvTaskDim<2, 8>@@the policy's task block size \\(Got\\) differs from the environment's task_dim")
_xfer_compile_test(mismatch_learned_env_dof_does_not_compile learned_env_dof_mismatch.cpp
  "-DEXPECT=SizesAgreeMappingTargetDofVsEnvDof<4, 3>@@target-arm dof")
# The UNN baseline (transfer/unn.hpp): a wrong composition of encoder, task module and decoder.
_xfer_compile_test(unn_control_compiles unn_control_compiles.cpp -DEXPECT_SUCCESS=1)
_xfer_compile_test(unn_decoder_out_mismatch_does_not_compile unn_decoder_out_mismatch.cpp
  "-DEXPECT=SizesAgreeUnnDecoderOutDimVsDof<3, 2>@@the decoder's out_dim \\(Got\\) differs from Dof \\(Expected\\)")
_xfer_compile_test(unn_latent_mismatch_does_not_compile unn_latent_mismatch.cpp
  "-DEXPECT=SizesAgreeUnnTaskModuleInDimVsLatentPlusTaskDim<7, 6>@@the task module's in_dim \\(Got\\) differs from the encoder's out_dim \\+ TaskDim \\(Expected\\)")
