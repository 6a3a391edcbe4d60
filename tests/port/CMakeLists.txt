# port/os without the tools: safe output files (replace_file, open_stream_output), the model loader.
mf_add_test(test_output_file SOURCES test_output_file.cpp LIBS motionflow_port)
# The model file loader's private copy: the file emptied or rewritten in use changes nothing.
mf_add_test(test_model_file_copy SOURCES test_model_file_copy.cpp LIBS motionflow_port)
