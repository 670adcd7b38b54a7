"""Test support shipped with jaxtaxi (the tests, studies and benchmarks use it; nothing in the
package does): an independent numpy/scipy implementation of the taxi model
(`numpy_reference`), model variants without one effect (`variants`) and a small, cheap
aircraft (`small_case`)."""
