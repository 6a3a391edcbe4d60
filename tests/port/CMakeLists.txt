# port/os without the tools: safe output files (replace_file, open_stream_output).
mf_add_test(test_output_file SOURCES test_output_file.cpp LIBS motionflow_port)
