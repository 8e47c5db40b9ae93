:- module(bridge,
          [ iras_call/3,               % +Name, +Args, -Result
            iras_true/2,               % +Name, +Args
            python_text/2,             % +Value, -Text
            load_rule_file/3,          % +File, +Module, -Problems
            load_source_file/3,        % +File, +Module, -Problems
            within_seconds/2,          % +Seconds, :Goal
            run_test_file/2            % +PltFile, -Report
          ]).

/** <module> The one way from Prolog into iras' Python predicates

Prolog reaches Python only through iras_call/3, which calls
`iras.logic.registry.dispatch(Name, Args)`; the registry (one table,
`docs/predicates.md`) binds each name to one Python function. Strings that
Python returns arrive as atoms, Python tuples `(A, B)` as `A-B` pairs,
lists as lists.

A Python exception raised inside such a call arrives here as the ISO error
term `error(python_error(Class, Message), _)`, so it can be caught like any
other Prolog error; python_text/2 gives the text of Message. No other
Prolog file calls janus itself.

This module also loads rule files while collecting their syntax errors and
warnings with file and line (load_rule_file/3), and runs a plunit file,
reporting each failed test by name (run_test_file/2).
*/

:- use_module(library(janus), [py_call/3]).
:- use_module(library(error), [must_be/2]).
:- use_module(library(lists), [member/2]).
:- use_module(library(plunit), [run_tests/2, load_test_files/1]).
:- use_module(library(time), [call_with_time_limit/2]).
:- use_module(rule_safety, [check_rule_file/3]).

%!  iras_call(+Name:atom, +Args:list, -Result) is det.
%
%   Call the registered Python predicate Name with the input arguments Args
%   and unify Result with what it returns.
%
%   ```
%   ?- iras_call(hypot, [3, 4], H).
%   H = 5.0.
%   ```
%
%   @error type_error(atom, Name) if Name is not an atom.
%   @error python_error(Class, Message) if the Python function raises.
iras_call(Name, Args, Result) :-
    must_be(atom, Name),
    must_be(list, Args),
    py_call('iras.logic.registry':dispatch(Name, Args), Result0,
            [py_string_as(atom)]),
    Result = Result0.

%!  iras_true(+Name:atom, +Args:list) is semidet.
%
%   True when the registered Python test Name returns a true value for Args;
%   the form for geometric and kinematic tests that succeed or fail.
%
%   ```
%   ?- iras_true(hypot, [0, 1]).
%   true.
%   ```
iras_true(Name, Args) :-
    iras_call(Name, Args, Result),
    Result \== false,
    Result \== @(false),
    Result \== [],
    Result \== 0.

%!  python_text(+Value, -Text) is det.
%
%   Text is the text of Value as Python's `str()` gives it, when Value is a
%   Python object reference (the Message of a `python_error(Class, Message)`
%   error is one); otherwise, or when `str()` raises, Text is Value itself.
%
%   ```
%   ?- catch(iras_call(hypot, [nan, 1], _), error(python_error(_, M), _), true),
%      python_text(M, T).
%   T = 'invalid argument x of hypot: \'nan\' (must be a number, not NaN)'.
%   ?- python_text(already_text, T).
%   T = already_text.
%   ```
python_text(Value, Text) :-
    (   blob(Value, BlobType), BlobType \== text,
        catch(py_call(str(Value), Text0, [py_string_as(atom)]), _, fail)
    ->  Text = Text0
    ;   Text = Value
    ).

:- dynamic collecting/1, problem/4, halt_refused/0.

%!  load_rule_file(+File:atom, +Module:atom, -Problems:list) is det.
%
%   Check File (rule_safety:check_rule_file/3: declarations only, no
%   expansion hooks, clause bodies that call only the file's own predicates,
%   iras's and safe built-ins); when that refuses it, Problems are its
%   problems and nothing of the file was run. Else load File into Module
%   (within rule_load_seconds/1) and unify Problems with the list of
%   `[Kind, File, Line, Message]` lists, one for each error or warning
%   SWI-Prolog reported while loading it (syntax errors, singleton warnings
%   of clauses that cannot work, exceptions from directives). Kind is
%   `error` or `warning`; Line is 0 where Prolog names none.
%
%   ```
%   ?- load_rule_file('my_rules.pl', user, P).
%   P = [].
%   ```
%
%   @error existence_error(source_sink, File) if File does not exist.
load_rule_file(File, Module, Problems) :-
    start_load(File, Module),
    check_rule_file(File, Module, Refused),
    (   Refused \== []
    ->  Problems = Refused                   % nothing of the file was run
    ;   rule_load_seconds(Limit),
        collect_load(File, call_with_time_limit(Limit, load_files(Module:File, [if(true)])),
                     Problems)
    ).

:- meta_predicate within_seconds(+, 0).

%!  within_seconds(+Seconds:number, :Goal) is semidet.
%
%   Call Goal once, stopped after Seconds with the error
%   `error(iras_time_limit(Seconds), _)` (the planner's callers map it to
%   PlanningTimeout: a rule body that loops ends in a message, not a hang).
%
%   ```
%   ?- within_seconds(1, true).
%   true.
%   ```
within_seconds(Seconds, Goal) :-
    must_be(number, Seconds),
    catch(call_with_time_limit(Seconds, Goal), time_limit_exceeded,
          throw(error(iras_time_limit(Seconds), _))).

%!  load_source_file(+File:atom, +Module:atom, -Problems:list) is det.
%
%   Load one of iras's own Prolog files into Module, collecting Problems as
%   load_rule_file/3 does, without its checks (iras's sources are trusted).
%
%   @error existence_error(source_sink, File) if File does not exist.
load_source_file(File, Module, Problems) :-
    start_load(File, Module),
    collect_load(File, load_files(Module:File, [if(true)]), Problems).

start_load(File, Module) :-
    must_be(atom, File),
    must_be(atom, Module),
    (   exists_file(File)
    ->  true
    ;   existence_error(source_sink, File)
    ),
    retractall(problem(_, _, _, _)),
    retractall(halt_refused).

collect_load(File, Load, Problems) :-
    setup_call_cleanup(
        assertz(collecting(File)),
        catch(Load, E, record_exception(File, E)),
        retractall(collecting(File))),
    findall([K, F, L, M], retract(problem(K, F, L, M)), Problems).

%   Loading a rule file (its declarations and clauses only: check_rule_file/3)
%   may take this long (s).
rule_load_seconds(20).

%   A rule file that halts Prolog (`:- halt.`) would end the whole iras
%   process, silently and with exit 0: while a file loads, halting is
%   cancelled and reported as an error of that file.
:- at_halt(bridge:refuse_halt_while_loading).

refuse_halt_while_loading :-
    (   collecting(File)
    ->  error_location(none, File, F, L),
        assertz(problem(error, F, L,
                        "the rule file calls halt: a rule file may not end the process")),
        assertz(halt_refused),
        cancel_halt(rule_file_halts)
    ;   true
    ).

record_exception(File, time_limit_exceeded) :- !,
    rule_load_seconds(Limit),
    format(string(Msg), "loading the rule file took more than ~w s", [Limit]),
    assertz(problem(error, File, 0, Msg)).
record_exception(File, E) :-
    message_to_codes(E, Msg),
    error_location(E, File, F, L),
    assertz(problem(error, F, L, Msg)).

:- multifile user:message_hook/3.
user:message_hook(Term, Kind, _Lines) :-
    memberchk(Kind, [error, warning]),
    collecting(File),
    message_to_codes(Term, Msg),
    error_location(Term, File, F, L),
    assertz(problem(Kind, F, L, Msg)),
    Kind == error.                       % errors are reported by iras, not printed

user:message_hook(cancel_halt(rule_file_halts), _, _) :-
    collecting(_).                       % the refused halt is reported as an error
user:message_hook(_, warning, _) :-
    collecting(_),
    halt_refused.                        % the directive that halted "failed": said already

message_to_codes(Term, Msg) :-
    (   catch(( '$messages':translate_message(Term, Lines, []),
                with_output_to(string(Msg0),
                               print_message_lines(current_output, '', Lines)),
                split_string(Msg0, "", "\n ", [Msg])
              ), _, fail)
    ->  true
    ;   format(string(Msg), "~q", [Term])
    ).

error_location(Term, Default, F, L) :-
    (   sub_term(file(F0, L0, _, _), Term), atom(F0), integer(L0)
    ->  F = F0, L = L0
    ;   sub_term(file(F0, L0), Term), atom(F0), integer(L0)
    ->  F = F0, L = L0
    ;   source_location(F0, L0)
    ->  F = F0, L = L0
    ;   F = Default, L = 0
    ).

%!  run_test_file(+PltFile:atom, -Report:dict) is det.
%
%   Load the plunit file PltFile and run its units. Report is a dict
%   `_{passed: P, failed: FailedNames, blocked: B}` where FailedNames lists
%   `Unit:Test` atoms of the tests that failed, raised or timed out.
%
%   ```
%   ?- run_test_file('iras/logic/prolog/bridge.plt', R).
%   R = _{blocked:0, failed:[], passed:4}.
%   ```
run_test_file(PltFile, Report) :-
    must_be(atom, PltFile),
    load_files(user:PltFile, [if(changed)]),
    file_units(PltFile, Units),
    run_tests(Units, [summary(Summary), silent(true), cleanup(false)]),
    findall(Name,
            ( member(U, Units),
              (   plunit:failed(U, T, _, _, _)
              ;   plunit:timeout(U, T, _, _, _)
              ),
              format(atom(Name), "~w:~w", [U, T])
            ),
            Failed),
    Report = _{passed: Summary.passed, failed: Failed, blocked: Summary.blocked}.

file_units(File, Units) :-
    absolute_file_name(File, Abs),
    findall(U, ( plunit:current_unit(U, _, _, _),
                 plunit:unit_file(U, Abs0),
                 absolute_file_name(Abs0, Abs)
               ), Units0),
    sort(Units0, Units).
