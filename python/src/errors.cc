// SPDX-License-Identifier: Apache-2.0
// p4pcal's exceptions: Error (a RuntimeError) is the base; a failed Status of kind
// kInvalidInput is also a ValueError, kUndetermined an UndeterminedError (an InvalidInputError),
// kFileNotFound a FileNotFoundError, kFileError an OSError, kInterrupted a KeyboardInterrupt (the
// Ctrl-C Interruptible did not see itself).
#include "binding.h"

namespace p4pcal::python {
namespace {

// Created once, when the module is imported (the interpreter holds them; never freed).
struct ExceptionClasses {
  PyObject* error = nullptr;
  PyObject* invalid_input = nullptr;
  PyObject* undetermined = nullptr;
  PyObject* file_error = nullptr;
  PyObject* missing_file = nullptr;
  PyObject* detection = nullptr;
};

ExceptionClasses& Classes() {
  static ExceptionClasses classes;  // the module's own state: one module per interpreter
  return classes;
}

PyObject* NewClass(py::module_& m, const char* name, const char* doc, py::tuple bases) {
  const std::string qualified = std::string("p4pcal.") + name;
  PyObject* cls = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (cls == nullptr) throw py::error_already_set();
  m.add_object(name, py::reinterpret_borrow<py::object>(cls));
  return cls;
}

PyObject* ClassOf(StatusKind kind) {
  const ExceptionClasses& c = Classes();
  switch (kind) {
    case StatusKind::kInvalidInput: return c.invalid_input;
    case StatusKind::kUndetermined: return c.undetermined;
    case StatusKind::kFileNotFound: return c.missing_file;
    case StatusKind::kFileError: return c.file_error;
    case StatusKind::kInterrupted: return PyExc_KeyboardInterrupt;
    case StatusKind::kOk: break;
  }
  return c.error;
}

}  // namespace

void RequireInitialised(py::handle object, const std::type_info& type) {
  const py::detail::type_info* info = py::detail::get_type_info(type);
  if (!object || info == nullptr || !PyObject_TypeCheck(object.ptr(), info->type)) return;  // not ours: the caster says
  const py::detail::value_and_holder v_h =
      reinterpret_cast<py::detail::instance*>(object.ptr())->get_value_and_holder(info, false);
  if (v_h && v_h.holder_constructed()) return;
  const std::string name = py::str(py::type::handle_of(object).attr("__name__"));
  throw py::type_error("p4pcal." + name +
                       ": this instance was never initialised (made by __new__ without __init__, or its unpickling "
                       "failed); make it with its constructor or a p4pcal function");
}

void BindErrors(py::module_& m) {
  ExceptionClasses& c = Classes();
  const py::handle runtime(PyExc_RuntimeError), value(PyExc_ValueError), os(PyExc_OSError),
      missing(PyExc_FileNotFoundError);
  c.error = NewClass(m, "Error", "A p4pcal call failed on its input; the message names the file, key, point or image.",
                     py::make_tuple(runtime));
  const py::handle error(c.error);
  c.invalid_input = NewClass(m, "InvalidInputError",
                             "An argument, option value, key or point p4pcal cannot use (also a ValueError).",
                             py::make_tuple(error, value));
  c.undetermined = NewClass(m, "UndeterminedError",
                            "Valid input that cannot determine what was asked: a set of views that does not determine "
                            "a parameter, named in the message (`p4pcal calibrate` exits 4).",
                            py::make_tuple(py::handle(c.invalid_input)));
  c.file_error = NewClass(m, "FileError", "A file that cannot be read or written (also an OSError).",
                          py::make_tuple(error, os));
  c.missing_file = NewClass(m, "MissingFileError", "A path that names no file (also a FileNotFoundError).",
                            py::make_tuple(py::handle(c.file_error), missing));
  c.detection = NewClass(m, "DetectionError",
                         "The target was not detected: `status` (not_found, unreadable, ...) and `reason`.",
                         py::make_tuple(error));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const DetectionFailure& e) {
      py::object instance = py::reinterpret_borrow<py::object>(Classes().detection)(e.text);
      instance.attr("status") = e.status;
      instance.attr("reason") = e.reason;
      PyErr_SetObject(Classes().detection, instance.ptr());
    } catch (const StatusError& e) {
      PyErr_SetString(ClassOf(e.status.kind()), e.status.message().c_str());
    }
  });
}

}  // namespace p4pcal::python
