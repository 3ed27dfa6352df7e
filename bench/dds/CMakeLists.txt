valved_add_bench(NAME bench_dds SOURCES bench_dds.cpp LIBS valved::dds)
