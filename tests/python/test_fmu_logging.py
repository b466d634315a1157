"""The FMUs' logging through a real printf-like importer logger (FMPy's C proxy formats
with vsnprintf and hands the text to Python), and errors as FMPy sees them:

- an illegal call sequence is an error whose reason is logged (category logStatusError);
- with debug logging on, the call trace (category logCalls) comes through, '%' intact;
- fmi2SetDebugLogging switches it off again; unknown categories are a warning (the known
  ones listed are set), not an error state;
- a refused state (outside the workspace limits) is logged under logStatusDiscard with the
  status fmi2Discard, naming the limit.
"""

from ctypes import byref

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, printLogMessage)
from fmpy.logging import addLoggerProxy
from fmpy import calloc, free


@pytest.fixture
def captured():
    """Messages (status, category, text) the FMU logs, and callbacks that record them."""
    messages = []

    def logger(env, instance, status, category, message):
        messages.append((status, category.decode(), message.decode()))

    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(logger)
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(cb))
    yield messages, cb
    # FMPy's proxy keeps one global target: give it back its default printer.
    restore = fmi2CallbackFunctions()
    restore.logger = fmi2CallbackLoggerTYPE(printLogMessage)
    addLoggerProxy(byref(restore))


def slave(path, unzipdir):
    md = read_model_description(path)
    return FMU2Slave(guid=md.guid, unzipDirectory=str(unzipdir), modelIdentifier=md.coSimulation.modelIdentifier,
                     instanceName="logging")


def test_illegal_call_sequence_is_a_logged_error(fmu_dist, captured, tmp_path):
    messages, cb = captured
    fmu = slave(fmu_dist["forward"], extract(fmu_dist["forward"], str(tmp_path / "fmu")))
    fmu.instantiate(callbacks=cb, loggingOn=False)
    with pytest.raises(FMICallException):
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    errors = [m for s, c, m in messages if c == "logStatusError" and s == 3]
    assert any("fmi2DoStep: illegal call sequence: the instance is in state Instantiated" in m for m in errors), messages
    assert not any(c == "logCalls" for _, c, _ in messages), "debug logging is off"
    fmu.reset()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    fmu.terminate()
    fmu.freeInstance()


def test_debug_logging_traces_calls_with_percent_signs_intact(fmu_dist, captured, tmp_path):
    messages, cb = captured
    # The resource path carries a '%' into a logged message: printf must not read it.
    unzipdir = extract(fmu_dist["inverse"], str(tmp_path / "100%done"))
    fmu = slave(fmu_dist["inverse"], unzipdir)
    fmu.instantiate(callbacks=cb, loggingOn=True)
    calls = [m for _, c, m in messages if c == "logCalls"]
    assert any("100%done" in m and "params.txt" in m for m in calls), messages
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.5)
    assert any("fmi2DoStep(currentCommunicationPoint = 0, communicationStepSize = 0.5)" in m
               for _, c, m in messages if c == "logCalls"), messages
    fmu.setDebugLogging(False, [])
    n = len(messages)
    fmu.doStep(currentCommunicationPoint=0.5, communicationStepSize=0.5)
    assert len(messages) == n, messages[n:]
    fmu.terminate()
    fmu.freeInstance()


def test_unknown_log_categories_are_a_warning_and_the_known_ones_are_set(fmu_dist, captured, tmp_path):
    messages, cb = captured
    fmu = slave(fmu_dist["forward"], extract(fmu_dist["forward"], str(tmp_path / "fmu")))
    fmu.instantiate(callbacks=cb, loggingOn=False)
    fmu.setDebugLogging(True, ["logEverything", "logCalls"])  # fmi2Warning: FMPy does not raise
    warnings = [m for s, c, m in messages if c == "logStatusWarning" and s == 1]
    assert any('unknown log category "logEverything" ignored' in m for m in warnings), messages
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    assert any(c == "logCalls" and "fmi2ExitInitializationMode" in m for _, c, m in messages), messages
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    fmu.terminate()
    fmu.freeInstance()


def test_a_refused_state_is_a_logged_discard(fmu_dist, captured, tmp_path):
    messages, cb = captured
    path = fmu_dist["forward"]
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = slave(path, extract(path, str(tmp_path / "fmu")))
    fmu.instantiate(callbacks=cb, loggingOn=False)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.setReal([vr["F2"]], [1e6])
    with pytest.raises(FMICallException) as e:
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.1)
    assert e.value.status == 2
    found = [m for s, c, m in messages if c == "logStatusDiscard" and s == 2]
    assert len(found) == 1 and "is refused: " in found[0] and "limits." in found[0], messages
    assert not [m for s, c, m in messages if s == 3], messages
    fmu.terminate()  # allowed in StepFailed
    fmu.freeInstance()
