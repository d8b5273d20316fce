kobito_bench(sim_bench SOURCES sim_bench.cpp LIBS kobito::sim)
kobito_bench(animation_bench SOURCES animation_bench.cpp LIBS kobito::animation)
kobito_bench(runtime_bench SOURCES runtime_bench.cpp LIBS kobito::runtime)
