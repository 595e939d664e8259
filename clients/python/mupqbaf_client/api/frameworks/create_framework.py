from http import HTTPStatus
from typing import Any

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.framework_spec import FrameworkSpec
from ...models.framework_view import FrameworkView
from ...models.problem import Problem
from ...types import UNSET, Response, Unset


def _get_kwargs(
    *,
    body: FrameworkSpec,
    idempotency_key: str | Unset = UNSET,
    if_match: str | Unset = UNSET,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}
    if not isinstance(idempotency_key, Unset):
        headers["Idempotency-Key"] = idempotency_key

    if not isinstance(if_match, Unset):
        headers["If-Match"] = if_match

    _kwargs: dict[str, Any] = {
        "method": "post",
        "url": "/v1/frameworks",
    }

    _kwargs["json"] = body.to_dict()

    headers["Content-Type"] = "application/json"

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> FrameworkView | Problem | None:
    if response.status_code == 200:
        response_200 = FrameworkView.from_dict(response.json())

        return response_200

    if response.status_code == 201:
        response_201 = FrameworkView.from_dict(response.json())

        return response_201

    if response.status_code == 400:
        response_400 = Problem.from_dict(response.json())

        return response_400

    if response.status_code == 401:
        response_401 = Problem.from_dict(response.json())

        return response_401

    if response.status_code == 403:
        response_403 = Problem.from_dict(response.json())

        return response_403

    if response.status_code == 405:
        response_405 = Problem.from_dict(response.json())

        return response_405

    if response.status_code == 409:
        response_409 = Problem.from_dict(response.json())

        return response_409

    if response.status_code == 412:
        response_412 = Problem.from_dict(response.json())

        return response_412

    if response.status_code == 413:
        response_413 = Problem.from_dict(response.json())

        return response_413

    if response.status_code == 414:
        response_414 = Problem.from_dict(response.json())

        return response_414

    if response.status_code == 415:
        response_415 = Problem.from_dict(response.json())

        return response_415

    if response.status_code == 422:
        response_422 = Problem.from_dict(response.json())

        return response_422

    if response.status_code == 431:
        response_431 = Problem.from_dict(response.json())

        return response_431

    if response.status_code == 500:
        response_500 = Problem.from_dict(response.json())

        return response_500

    if response.status_code == 503:
        response_503 = Problem.from_dict(response.json())

        return response_503

    if response.status_code == 507:
        response_507 = Problem.from_dict(response.json())

        return response_507

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[FrameworkView | Problem]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    *,
    client: AuthenticatedClient,
    body: FrameworkSpec,
    idempotency_key: str | Unset = UNSET,
    if_match: str | Unset = UNSET,
) -> Response[FrameworkView | Problem]:
    """Creates a framework, or a new revision of an existing one (issue 24), after checking ids,
    scores and the MUP-QBAF structure rules and running the test cases the body carries.

     - A new id makes revision 1 (201).
    - An existing id makes revision n + 1 (201), unless the body (framework and tests; the
      `note` aside) is the latest revision's: then nothing is written and the latest is answered
      (200).
    - `If-Match: "n"` makes it conditional on the latest revision being n (412 otherwise, with the
      current `ETag`; on an id with no framework every tag fails).
    - A body carrying `tests` is refused (422 `test-failed`, `field` naming `tests[i]`) unless all
      of them pass on the body's framework.

    Sessions keep running on the revision they were created on until migrated. With
    `Idempotency-Key`, a retry answers the first outcome.

    With API keys on, needs a key of role `admin` or above.

    Args:
        idempotency_key (str | Unset):
        if_match (str | Unset):
        body (FrameworkSpec): A MUP-QBAF template: the options, users, every argument that may
            occur and the relations. Example: {'arguments': [{'base_score': 0.6, 'id': 'N1', 'label':
            'The ward round is running late', 'owner': 'nurse'}, {'base_score': 0.7, 'id': 'P1',
            'label': 'Fast motion frightens me', 'owner': 'patient'}, {'base_score': 0.8, 'id': 'O1',
            'label': 'An obstacle is in the corridor', 'owner': 'task'}], 'id': 'corridor-speed',
            'name': 'Move fast or slow', 'note': 'First version, agreed with the ward team',
            'options': [{'id': 'fast', 'label': 'Move fast'}, {'id': 'slow', 'label': 'Move slowly'}],
            'relations': [{'from': 'N1', 'to': 'fast', 'type': 'support'}, {'from': 'P1', 'to':
            'fast', 'type': 'attack'}, {'from': 'P1', 'to': 'slow', 'type': 'support'}, {'from': 'O1',
            'to': 'fast', 'type': 'attack'}], 'tests': [{'active': ['N1'], 'expect': {'selected':
            'fast'}, 'name': 'late round, clear corridor', 'preferences': {'nurse': {'fast': '+',
            'slow': '-'}}}, {'active': ['P1', 'O1'], 'expect': {'most_influential': {'argument':
            'P1'}, 'selected': 'slow'}, 'name': 'a frightened patient and an obstacle: slow',
            'preferences': {'patient': {'fast': '-', 'slow': '+'}}}], 'tie_policy': 'prefer:slow',
            'users': [{'id': 'nurse', 'label': 'Nurse'}, {'id': 'patient', 'label': 'Patient'}]}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[FrameworkView | Problem]
    """

    kwargs = _get_kwargs(
        body=body,
        idempotency_key=idempotency_key,
        if_match=if_match,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    *,
    client: AuthenticatedClient,
    body: FrameworkSpec,
    idempotency_key: str | Unset = UNSET,
    if_match: str | Unset = UNSET,
) -> FrameworkView | Problem | None:
    """Creates a framework, or a new revision of an existing one (issue 24), after checking ids,
    scores and the MUP-QBAF structure rules and running the test cases the body carries.

     - A new id makes revision 1 (201).
    - An existing id makes revision n + 1 (201), unless the body (framework and tests; the
      `note` aside) is the latest revision's: then nothing is written and the latest is answered
      (200).
    - `If-Match: "n"` makes it conditional on the latest revision being n (412 otherwise, with the
      current `ETag`; on an id with no framework every tag fails).
    - A body carrying `tests` is refused (422 `test-failed`, `field` naming `tests[i]`) unless all
      of them pass on the body's framework.

    Sessions keep running on the revision they were created on until migrated. With
    `Idempotency-Key`, a retry answers the first outcome.

    With API keys on, needs a key of role `admin` or above.

    Args:
        idempotency_key (str | Unset):
        if_match (str | Unset):
        body (FrameworkSpec): A MUP-QBAF template: the options, users, every argument that may
            occur and the relations. Example: {'arguments': [{'base_score': 0.6, 'id': 'N1', 'label':
            'The ward round is running late', 'owner': 'nurse'}, {'base_score': 0.7, 'id': 'P1',
            'label': 'Fast motion frightens me', 'owner': 'patient'}, {'base_score': 0.8, 'id': 'O1',
            'label': 'An obstacle is in the corridor', 'owner': 'task'}], 'id': 'corridor-speed',
            'name': 'Move fast or slow', 'note': 'First version, agreed with the ward team',
            'options': [{'id': 'fast', 'label': 'Move fast'}, {'id': 'slow', 'label': 'Move slowly'}],
            'relations': [{'from': 'N1', 'to': 'fast', 'type': 'support'}, {'from': 'P1', 'to':
            'fast', 'type': 'attack'}, {'from': 'P1', 'to': 'slow', 'type': 'support'}, {'from': 'O1',
            'to': 'fast', 'type': 'attack'}], 'tests': [{'active': ['N1'], 'expect': {'selected':
            'fast'}, 'name': 'late round, clear corridor', 'preferences': {'nurse': {'fast': '+',
            'slow': '-'}}}, {'active': ['P1', 'O1'], 'expect': {'most_influential': {'argument':
            'P1'}, 'selected': 'slow'}, 'name': 'a frightened patient and an obstacle: slow',
            'preferences': {'patient': {'fast': '-', 'slow': '+'}}}], 'tie_policy': 'prefer:slow',
            'users': [{'id': 'nurse', 'label': 'Nurse'}, {'id': 'patient', 'label': 'Patient'}]}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        FrameworkView | Problem
    """

    return sync_detailed(
        client=client,
        body=body,
        idempotency_key=idempotency_key,
        if_match=if_match,
    ).parsed


async def asyncio_detailed(
    *,
    client: AuthenticatedClient,
    body: FrameworkSpec,
    idempotency_key: str | Unset = UNSET,
    if_match: str | Unset = UNSET,
) -> Response[FrameworkView | Problem]:
    """Creates a framework, or a new revision of an existing one (issue 24), after checking ids,
    scores and the MUP-QBAF structure rules and running the test cases the body carries.

     - A new id makes revision 1 (201).
    - An existing id makes revision n + 1 (201), unless the body (framework and tests; the
      `note` aside) is the latest revision's: then nothing is written and the latest is answered
      (200).
    - `If-Match: "n"` makes it conditional on the latest revision being n (412 otherwise, with the
      current `ETag`; on an id with no framework every tag fails).
    - A body carrying `tests` is refused (422 `test-failed`, `field` naming `tests[i]`) unless all
      of them pass on the body's framework.

    Sessions keep running on the revision they were created on until migrated. With
    `Idempotency-Key`, a retry answers the first outcome.

    With API keys on, needs a key of role `admin` or above.

    Args:
        idempotency_key (str | Unset):
        if_match (str | Unset):
        body (FrameworkSpec): A MUP-QBAF template: the options, users, every argument that may
            occur and the relations. Example: {'arguments': [{'base_score': 0.6, 'id': 'N1', 'label':
            'The ward round is running late', 'owner': 'nurse'}, {'base_score': 0.7, 'id': 'P1',
            'label': 'Fast motion frightens me', 'owner': 'patient'}, {'base_score': 0.8, 'id': 'O1',
            'label': 'An obstacle is in the corridor', 'owner': 'task'}], 'id': 'corridor-speed',
            'name': 'Move fast or slow', 'note': 'First version, agreed with the ward team',
            'options': [{'id': 'fast', 'label': 'Move fast'}, {'id': 'slow', 'label': 'Move slowly'}],
            'relations': [{'from': 'N1', 'to': 'fast', 'type': 'support'}, {'from': 'P1', 'to':
            'fast', 'type': 'attack'}, {'from': 'P1', 'to': 'slow', 'type': 'support'}, {'from': 'O1',
            'to': 'fast', 'type': 'attack'}], 'tests': [{'active': ['N1'], 'expect': {'selected':
            'fast'}, 'name': 'late round, clear corridor', 'preferences': {'nurse': {'fast': '+',
            'slow': '-'}}}, {'active': ['P1', 'O1'], 'expect': {'most_influential': {'argument':
            'P1'}, 'selected': 'slow'}, 'name': 'a frightened patient and an obstacle: slow',
            'preferences': {'patient': {'fast': '-', 'slow': '+'}}}], 'tie_policy': 'prefer:slow',
            'users': [{'id': 'nurse', 'label': 'Nurse'}, {'id': 'patient', 'label': 'Patient'}]}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[FrameworkView | Problem]
    """

    kwargs = _get_kwargs(
        body=body,
        idempotency_key=idempotency_key,
        if_match=if_match,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    *,
    client: AuthenticatedClient,
    body: FrameworkSpec,
    idempotency_key: str | Unset = UNSET,
    if_match: str | Unset = UNSET,
) -> FrameworkView | Problem | None:
    """Creates a framework, or a new revision of an existing one (issue 24), after checking ids,
    scores and the MUP-QBAF structure rules and running the test cases the body carries.

     - A new id makes revision 1 (201).
    - An existing id makes revision n + 1 (201), unless the body (framework and tests; the
      `note` aside) is the latest revision's: then nothing is written and the latest is answered
      (200).
    - `If-Match: "n"` makes it conditional on the latest revision being n (412 otherwise, with the
      current `ETag`; on an id with no framework every tag fails).
    - A body carrying `tests` is refused (422 `test-failed`, `field` naming `tests[i]`) unless all
      of them pass on the body's framework.

    Sessions keep running on the revision they were created on until migrated. With
    `Idempotency-Key`, a retry answers the first outcome.

    With API keys on, needs a key of role `admin` or above.

    Args:
        idempotency_key (str | Unset):
        if_match (str | Unset):
        body (FrameworkSpec): A MUP-QBAF template: the options, users, every argument that may
            occur and the relations. Example: {'arguments': [{'base_score': 0.6, 'id': 'N1', 'label':
            'The ward round is running late', 'owner': 'nurse'}, {'base_score': 0.7, 'id': 'P1',
            'label': 'Fast motion frightens me', 'owner': 'patient'}, {'base_score': 0.8, 'id': 'O1',
            'label': 'An obstacle is in the corridor', 'owner': 'task'}], 'id': 'corridor-speed',
            'name': 'Move fast or slow', 'note': 'First version, agreed with the ward team',
            'options': [{'id': 'fast', 'label': 'Move fast'}, {'id': 'slow', 'label': 'Move slowly'}],
            'relations': [{'from': 'N1', 'to': 'fast', 'type': 'support'}, {'from': 'P1', 'to':
            'fast', 'type': 'attack'}, {'from': 'P1', 'to': 'slow', 'type': 'support'}, {'from': 'O1',
            'to': 'fast', 'type': 'attack'}], 'tests': [{'active': ['N1'], 'expect': {'selected':
            'fast'}, 'name': 'late round, clear corridor', 'preferences': {'nurse': {'fast': '+',
            'slow': '-'}}}, {'active': ['P1', 'O1'], 'expect': {'most_influential': {'argument':
            'P1'}, 'selected': 'slow'}, 'name': 'a frightened patient and an obstacle: slow',
            'preferences': {'patient': {'fast': '-', 'slow': '+'}}}], 'tie_policy': 'prefer:slow',
            'users': [{'id': 'nurse', 'label': 'Nurse'}, {'id': 'patient', 'label': 'Patient'}]}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        FrameworkView | Problem
    """

    return (
        await asyncio_detailed(
            client=client,
            body=body,
            idempotency_key=idempotency_key,
            if_match=if_match,
        )
    ).parsed
